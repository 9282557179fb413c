wb_add_gtest(schmidts_test SOURCES schmidts_test.cpp LIBS wb_methods)
