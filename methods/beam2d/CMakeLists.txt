add_library(wb_method_beam2d STATIC beam2d.cpp)
target_link_libraries(wb_method_beam2d PUBLIC wb_framework)
