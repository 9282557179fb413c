wb_add_gtest(conformance_test SOURCES conformance_test.cpp LIBS wb_methods)
wb_add_gtest(pseudoinverse_test SOURCES pseudoinverse_test.cpp point_mass_test.cpp groten_1d_test.cpp
             LIBS wb_methods)
wb_add_gtest(hostility_test SOURCES hostility_test.cpp LIBS wb_methods)
wb_add_gtest(ipopt_threads_test SOURCES ipopt_threads_test.cpp LIBS wb_methods)
