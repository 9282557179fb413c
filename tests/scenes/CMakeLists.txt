# scenes_test: the scenes alone (physics, determinism, truth structure).
# scenes_methods_test: the decomposition methods on the recorded scenes (truth vs `opt`, the
# papers' findings); tests needing a method not yet in the catalogue skip with a message.
wb_add_gtest(scenes_test
  SOURCES scene_test_util.cpp walker_test.cpp beam_test.cpp random_test.cpp
    apparent_impedance_test.cpp cooperative_arms_test.cpp grasp_test.cpp
  LIBS wb_scenes)
wb_add_gtest(scenes_methods_test
  SOURCES scene_test_util.cpp method_util.cpp walker_methods_test.cpp beam_methods_test.cpp
    random_methods_test.cpp cooperative_arms_methods_test.cpp
    grasp_methods_test.cpp
  LIBS wb_scenes wb_methods)
