# The installed package as a consumer sees it: install this build into a temporary prefix,
# check the package files for build-tree paths and the headers for includes that were not
# installed, configure and build examples/controller against the prefix (find_package and
# pkg-config), run it and check what it prints (install_example.cmake).
find_program(WB_PKG_CONFIG_FOR_TEST NAMES pkg-config pkgconf REQUIRED)
string(TOUPPER "${CMAKE_BUILD_TYPE}" wb_build_type_upper)
# The sanitizer stage builds the example with the same instrumentation as the libraries: the
# installed archives need the sanitizer runtimes at link time anyway, and the example's loop
# (Eigen code inlined from the installed headers, the allocation counter's ASan path) is then
# checked under ASan+UBSan as well.
if(WB_SANITIZE)
  set(wb_example_flags "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer")
else()
  set(wb_example_flags "")
endif()
add_test(NAME install.consumers
         COMMAND ${CMAKE_COMMAND}
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 "-DCXX_FLAGS=${wb_example_flags}"
                 "-DCXX_FLAGS_CONFIG=${CMAKE_CXX_FLAGS_${wb_build_type_upper}}"
                 -DPKG_CONFIG=${WB_PKG_CONFIG_FOR_TEST}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_example.cmake)
set_tests_properties(install.consumers PROPERTIES TIMEOUT 600 LABELS install)
