# The problem of eq. 17–21 (plausible_problem.cpp), the ipm (socp_*.cpp; its internal headers are
# in detail/), the ipopt backend and the method.
set(WB_SOCP_SOURCES socp_setup.cpp socp_kkt.cpp socp_start.cpp socp_driver.cpp socp_ipm.cpp)
add_library(wb_method_optimization STATIC plausible_problem.cpp ${WB_SOCP_SOURCES} ipopt_backend.cpp
                                          opt_method.cpp)
target_link_libraries(wb_method_optimization PUBLIC wb_framework PRIVATE PkgConfig::IPOPT)
# The ipm takes ~7 square roots per cone and iteration; without errno (which nothing reads) each
# is one instruction instead of a check and a library call. Results are unchanged (IEEE sqrt).
set_source_files_properties(${WB_SOCP_SOURCES} PROPERTIES COMPILE_OPTIONS -fno-math-errno)
