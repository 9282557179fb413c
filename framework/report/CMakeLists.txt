# Reports from the results database: comparison tables and gnuplot plots.
add_library(wb_report STATIC report.cpp table_format.cpp compare.cpp plots.cpp html_report.cpp)
target_link_libraries(wb_report PUBLIC wb_results wb_framework PRIVATE wb_core wb_experiment)
