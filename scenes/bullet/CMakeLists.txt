# The Bullet world owner, Eigen<->Bullet conversions and sensor helpers. Bullet stays behind this
# library: its headers appear only in scenes/bullet/*.hpp (internal) and scene .cpp files.
add_library(wb_scene_bullet STATIC bullet_world.cpp)
target_link_libraries(wb_scene_bullet PUBLIC wb_framework PkgConfig::BULLET)
