wb_add_gtest(opt_test SOURCES opt_test.cpp small_cholesky_test.cpp LIBS wb_method_optimization)
