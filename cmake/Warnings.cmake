# Warnings on and clean; sanitizers for the debug preset.
add_library(wb_options INTERFACE)
target_compile_options(wb_options INTERFACE -Wall -Wextra -Wpedantic -Wconversion
                       -Wno-sign-conversion -Wshadow -Wnon-virtual-dtor
                       # GCC 12 reports false -Wrestrict positives inside std::string (GCC PR 105329).
                       -Wno-restrict)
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
