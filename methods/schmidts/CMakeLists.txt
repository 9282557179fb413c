add_library(wb_method_schmidts STATIC schmidts.cpp)
target_link_libraries(wb_method_schmidts PUBLIC wb_framework PRIVATE PkgConfig::IPOPT)
