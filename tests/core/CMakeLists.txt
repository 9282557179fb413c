wb_add_gtest(core_test SOURCES grasp_test.cpp measures_test.cpp params_test.cpp LIBS wb_framework)
