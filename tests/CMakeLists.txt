# Tests mirror the source tree. wb_add_gtest() builds one GoogleTest binary and registers its
# tests with CTest; every sub-folder with a CMakeLists.txt is added.
include(GoogleTest)

function(wb_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE wb_test_support ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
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
