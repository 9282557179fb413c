# Fuzz targets: the corpus replay runs in every build; libFuzzer executables only in the
# `fuzz` preset (clang, WB_FUZZ=ON), driven by scripts/fuzz.sh.
add_library(wb_fuzz_targets STATIC fuzz_targets.cpp)
target_link_libraries(wb_fuzz_targets PUBLIC wb_app wb_runner wb_recording)
# ExperimentPlanning starts from the shipped experiment files.
target_compile_definitions(wb_fuzz_targets PRIVATE
                           WB_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/experiments")

wb_add_gtest(fuzz_corpus_test SOURCES corpus_regression_test.cpp LIBS wb_fuzz_targets)
target_compile_definitions(fuzz_corpus_test PRIVATE
                           WB_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")

if(WB_FUZZ)
  foreach(target DecomposeJson RecordingCsv GraspDescription ExperimentToml ExperimentPlanning
                 AnalyzeRecording)
    string(TOLOWER ${target} lower)
    add_executable(fuzz_${lower} fuzz_main.cpp)
    target_compile_definitions(fuzz_${lower} PRIVATE WB_FUZZ_TARGET=${target})
    target_link_libraries(fuzz_${lower} PRIVATE wb_fuzz_targets)
    target_link_options(fuzz_${lower} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
