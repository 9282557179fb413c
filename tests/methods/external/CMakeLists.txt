# The external method against small programs. Debian's python3 comes first: python3-numpy
# (scripts/setup.sh) installs numpy for it, which the shipped example needs.
find_program(WB_TEST_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(WB_TEST_PYTHON3 python3)
wb_add_gtest(external_method_test SOURCES external_method_test.cpp LIBS wb_methods wb_scenes)
target_compile_definitions(external_method_test PRIVATE WB_PYTHON3="${WB_TEST_PYTHON3}"
                           WB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

wb_add_gtest(external_cli_test SOURCES external_cli_test.cpp LIBS wb_results)
target_compile_definitions(external_cli_test PRIVATE WB_PYTHON3="${WB_TEST_PYTHON3}"
                           WB_SOURCE_DIR="${CMAKE_SOURCE_DIR}" WB_BENCH_PATH="$<TARGET_FILE:bench>")
add_dependencies(external_cli_test bench)
