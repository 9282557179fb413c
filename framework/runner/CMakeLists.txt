# The runner: records scenes, runs methods over the samples, measures, aggregates, writes cells.
set(WB_BUILD_INFO_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info_generated.hpp)
add_custom_target(wb_build_info_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${WB_BUILD_INFO_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${WB_BUILD_INFO_HEADER}
  COMMENT "Recording the git commit for the reproducibility record")

add_library(wb_runner STATIC aggregate.cpp build_info.cpp progress.cpp runner.cpp timing.cpp)
add_dependencies(wb_runner wb_build_info_header)
target_include_directories(wb_runner PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(wb_runner PRIVATE
  WB_BUILD_VERSION="${PROJECT_VERSION}"
  WB_BUILD_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  WB_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(wb_runner PUBLIC wb_experiment wb_results Threads::Threads
                      PRIVATE benchmark::benchmark)
