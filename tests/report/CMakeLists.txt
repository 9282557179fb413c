# Reports (tables, plots) over databases written by the runner with fake scenes and methods.
wb_add_gtest(report_test SOURCES report_test.cpp
             LIBS wb_report wb_runner wb_runner_test_fakes)
wb_add_gtest(table_format_test SOURCES table_format_test.cpp LIBS wb_report)
# bench compare: the Mann–Whitney U test and comparisons of code versions and databases.
wb_add_gtest(compare_test SOURCES compare_test.cpp LIBS wb_report wb_runner wb_runner_test_fakes)
