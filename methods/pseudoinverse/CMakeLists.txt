add_library(wb_method_pseudoinverse STATIC gm_plus.cpp inertia_weighted.cpp nonsqueezing.cpp pinv.cpp )
target_link_libraries(wb_method_pseudoinverse PUBLIC wb_framework)
