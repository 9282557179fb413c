add_library(wb_method_optimization STATIC socp_ipm.cpp ipopt_backend.cpp opt_method.cpp)
target_link_libraries(wb_method_optimization PUBLIC wb_framework PRIVATE PkgConfig::IPOPT)
# The ipm takes ~7 square roots per cone and iteration; without errno (which nothing reads) each
# is one instruction instead of a check and a library call. Results are unchanged (IEEE sqrt).
set_source_files_properties(socp_ipm.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
