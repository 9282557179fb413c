# Scenes: scenes/bullet (the Bullet world owner and sensor helpers, wb_scene_bullet) and one
# folder per scene, each defining wb_scene_<folder> in its own CMakeLists.txt; catalog.cpp is
# the one explicit list and links them all.
file(GLOB WB_SCENE_DIR_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
set(WB_SCENE_LIBS "")
foreach(scene_file ${WB_SCENE_DIR_FILES})
  get_filename_component(scene_dir ${scene_file} DIRECTORY)
  get_filename_component(scene ${scene_dir} NAME)
  add_subdirectory(${scene})
  list(APPEND WB_SCENE_LIBS wb_scene_${scene})
endforeach()
add_library(wb_scenes STATIC catalog.cpp)
target_link_libraries(wb_scenes PUBLIC wb_framework ${WB_SCENE_LIBS})
