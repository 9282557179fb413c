# Warnings on and clean; sanitizers for the debug preset.
add_library(wb_options INTERFACE)
target_compile_options(wb_options INTERFACE -Wall -Wextra -Wpedantic -Wconversion
                       -Wno-sign-conversion -Wshadow -Wnon-virtual-dtor
                       # GCC 12 reports false -Wrestrict positives inside std::string (GCC PR 105329);
                       # clang has no such warning.
                       $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(WB_WERROR)
  target_compile_options(wb_options INTERFACE -Werror)
endif()
target_include_directories(wb_options INTERFACE ${CMAKE_SOURCE_DIR})
# Eigen checks set_is_malloc_allowed(false) (asserting builds only); used by allocation tests.
target_compile_definitions(wb_options INTERFACE EIGEN_RUNTIME_NO_MALLOC)
if(WB_SANITIZE)
  target_compile_options(wb_options INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(wb_options INTERFACE -fsanitize=address,undefined)
endif()

# Fuzzing (clang only): libraries get coverage instrumentation, fuzz executables link libFuzzer.
option(WB_FUZZ "Build libFuzzer targets (needs clang)" OFF)
if(WB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WB_FUZZ needs clang (the fuzz preset uses clang++-14)")
  endif()
  target_compile_options(wb_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-omit-frame-pointer -g)
  target_link_options(wb_options INTERFACE -fsanitize=address,undefined)
endif()
