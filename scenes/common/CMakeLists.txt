# Helpers shared by the scenes (smooth profiles, ground-truth formulas); no Bullet.
add_library(wb_scene_common STATIC profiles.cpp truth.cpp)
target_link_libraries(wb_scene_common PUBLIC wb_framework)
