# Google Benchmark micro-benchmarks (Release build): every *_benchmark.cpp is one executable.
file(GLOB WB_BENCHMARK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
foreach(source ${WB_BENCHMARK_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE wb_methods wb_scenes wb_test_support benchmark::benchmark)
endforeach()
# opt on the shipped scenes' samples: the problem file of the regression's scene families.
target_compile_definitions(
  opt_scene_benchmark
  PRIVATE WB_SCENE_PROBLEMS="${CMAKE_SOURCE_DIR}/tests/regression/scene_problems.txt")
