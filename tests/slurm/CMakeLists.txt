# scripts/slurm on a private single-node Slurm cluster (slurmctld, slurmd and munge started by
# the test in a temporary folder): job array, merge after it, resubmission of single tasks.
# Skipped (exit 77) only where the Slurm or munge binaries are missing; scripts/setup.sh
# installs them. Takes about 15 s.
add_test(NAME slurm_array_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_array_test.sh $<TARGET_FILE:bench>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_array_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
