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
# Eigen turns its glibc "malloc is already aligned" shortcut off under AddressSanitizer and then
# allocates with its own offset allocator (aligned_malloc stores the offset before the block).
# Prebuilt libraries that use Eigen (orocos KDL) were compiled with the shortcut and free such
# blocks with plain free(): a bad free, since the linker keeps one copy of each inline Eigen
# function. ASan's malloc is 16-byte aligned on x86-64 as glibc's is (Eigen asserts it on every
# allocation in these builds), so the sanitizer and fuzz builds keep the shortcut too.
set(WB_EIGEN_SANITIZER_DEFINITIONS EIGEN_MALLOC_ALREADY_ALIGNED=1)
if(WB_SANITIZE)
  target_compile_definitions(wb_options INTERFACE ${WB_EIGEN_SANITIZER_DEFINITIONS})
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
  target_compile_definitions(wb_options INTERFACE ${WB_EIGEN_SANITIZER_DEFINITIONS})
  target_compile_options(wb_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-omit-frame-pointer -g)
  target_link_options(wb_options INTERFACE -fsanitize=address,undefined)
endif()
