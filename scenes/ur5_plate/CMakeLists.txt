# The UR5 arm model (KDL) and the four-arm plate scene (Bullet multibodies).
add_library(wb_scene_ur5_plate STATIC ur5_model.cpp ur5_bullet.cpp ur5_plate_layout.cpp ur5_plate_scene.cpp)
target_link_libraries(wb_scene_ur5_plate PUBLIC wb_framework wb_scene_bullet
  PRIVATE wb_scene_common PkgConfig::OROCOS_KDL)
