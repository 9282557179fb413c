# Fake scenes and methods shared by the runner, experiment and results tests.
add_library(wb_runner_test_fakes STATIC fake_plugins.cpp)
target_link_libraries(wb_runner_test_fakes PUBLIC wb_framework)
wb_add_gtest(runner_test SOURCES runner_test.cpp LIBS wb_runner wb_runner_test_fakes)
