wb_add_gtest(recording_test SOURCES recording_test.cpp LIBS wb_recording)
