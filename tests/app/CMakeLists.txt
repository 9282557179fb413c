wb_add_gtest(decompose_cli_test SOURCES decompose_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(decompose_cli_test PRIVATE WB_BENCH_PATH="$<TARGET_FILE:bench>")
add_dependencies(decompose_cli_test bench)

wb_add_gtest(analyze_cli_test SOURCES analyze_cli_test.cpp)
target_compile_definitions(analyze_cli_test PRIVATE WB_BENCH_PATH="$<TARGET_FILE:bench>"
                           WB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(analyze_cli_test bench)

wb_add_gtest(report_cli_test SOURCES report_cli_test.cpp)
target_compile_definitions(report_cli_test PRIVATE WB_BENCH_PATH="$<TARGET_FILE:bench>"
                           WB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(report_cli_test bench)
