# Known answers link beam2d alone; the cross-check against `opt` needs the catalogue.
wb_add_gtest(beam2d_test SOURCES beam2d_test.cpp LIBS wb_method_beam2d)
wb_add_gtest(beam2d_opt_test SOURCES beam2d_opt_test.cpp beam2d_instances.cpp LIBS wb_methods)
