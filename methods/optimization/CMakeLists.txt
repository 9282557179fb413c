add_library(wb_method_optimization STATIC socp_ipm.cpp ipopt_backend.cpp opt_method.cpp)
target_link_libraries(wb_method_optimization PUBLIC wb_framework PRIVATE PkgConfig::IPOPT)
