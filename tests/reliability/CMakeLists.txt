# Reliability of the built `bench run`: interrupted runs (SIGINT and SIGKILL, repeatedly) resume
# to the uninterrupted aggregates, concurrent runs on one database, a read-only database and a
# full disk give clear errors, every command on hostile input under a 4 GiB address-space limit
# ends with a clear message and leaves the database intact, and results do not depend on the
# run or the job count.
wb_add_gtest(reliability_cli_test SOURCES reliability_cli_test.cpp LIBS wb_scenes wb_methods SQLite::SQLite3)
target_compile_definitions(reliability_cli_test PRIVATE WB_BENCH_PATH="$<TARGET_FILE:bench>"
                           WB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(reliability_cli_test bench)
