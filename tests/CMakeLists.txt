# Tests mirror the source tree. wb_add_gtest() builds one GoogleTest binary and registers its
# tests with CTest; every sub-folder with a CMakeLists.txt is added.
include(GoogleTest)

# Per-test timeout [s] (this property, not the test presets' timeout, applies to every test).
# Under ASan+UBSan the slowest tests run 7-20x longer than in Release (minutes each on 2 cores),
# so the sanitized build allows more; 20 min still bounds a hung test well inside CI's limit.
if(WB_SANITIZE)
  set(WB_TEST_TIMEOUT_S 1200)
else()
  set(WB_TEST_TIMEOUT_S 600)
endif()

function(wb_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE wb_test_support ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${WB_TEST_TIMEOUT_S})
endfunction()

add_subdirectory(support)
file(GLOB WB_TEST_DIR_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt
     ${CMAKE_CURRENT_SOURCE_DIR}/*/*/CMakeLists.txt)
foreach(test_file ${WB_TEST_DIR_FILES})
  get_filename_component(test_dir ${test_file} DIRECTORY)
  if(NOT test_dir STREQUAL "${CMAKE_CURRENT_SOURCE_DIR}/support")
    add_subdirectory(${test_dir})
  endif()
endforeach()
