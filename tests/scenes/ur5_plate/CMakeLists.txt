# ur5_plate_test: the UR5 model (KDL) against Bullet's multibody and finite differences, and
# the four-arm plate scene (Verginis Sec. IV) with its signals as the runner stores them.
# Not in the sanitizer build: KDL is a prebuilt library whose inline Eigen code (JacobiSVD in
# its IK solver) links to the instantiations of our ASan-built sources, which allocate with
# Eigen's offset allocator under ASan, while KDL's own compiled destructors free with plain
# free(): AddressSanitizer reports a bad free in the first test that builds the arm model. The
# Release stage runs every test here.
if(NOT WB_SANITIZE)
  wb_add_gtest(ur5_plate_test
    SOURCES ur5_model_test.cpp ur5_plate_test.cpp ur5_plate_methods_test.cpp
      ur5_plate_signals_test.cpp ../scene_test_util.cpp ../method_util.cpp
    LIBS wb_scenes wb_methods wb_runner)
  target_link_libraries(ur5_plate_test PRIVATE wb_scene_ur5_plate)
endif()
