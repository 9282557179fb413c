# Integration tests of the built `bench run/query/report/merge` on experiments/smoke.toml.
wb_add_gtest(run_cli_test SOURCES run_cli_test.cpp LIBS wb_results wb_scenes)
target_compile_definitions(run_cli_test PRIVATE WB_BENCH_PATH="$<TARGET_FILE:bench>"
                           WB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(run_cli_test bench)
