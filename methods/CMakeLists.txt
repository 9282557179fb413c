# One folder per method family, each defining the library wb_method_<folder> in its own
# CMakeLists.txt; catalog.cpp is the one explicit list and links them all.
file(GLOB WB_METHOD_FAMILY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
set(WB_METHOD_LIBS "")
foreach(family_file ${WB_METHOD_FAMILY_FILES})
  get_filename_component(family_dir ${family_file} DIRECTORY)
  get_filename_component(family ${family_dir} NAME)
  add_subdirectory(${family})
  list(APPEND WB_METHOD_LIBS wb_method_${family})
endforeach()
add_library(wb_methods STATIC catalog.cpp)
target_link_libraries(wb_methods PUBLIC wb_framework ${WB_METHOD_LIBS})
