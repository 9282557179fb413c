# ur5_plate_test: the UR5 model (KDL) against Bullet's multibody and finite differences, and
# the four-arm plate scene (Verginis Sec. IV) with its signals as the runner stores them. Runs in
# both stages; the sanitizer build shares KDL's Eigen allocator (see cmake/Warnings.cmake).
wb_add_gtest(ur5_plate_test
  SOURCES ur5_model_test.cpp ur5_plate_test.cpp ur5_plate_methods_test.cpp
    ur5_plate_signals_test.cpp ../scene_test_util.cpp ../method_util.cpp
  LIBS wb_scenes wb_methods wb_runner)
target_link_libraries(ur5_plate_test PRIVATE wb_scene_ur5_plate)
