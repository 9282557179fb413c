# Reports (tables, plots, the HTML page) over databases written by the runner with fake scenes
# and methods.
wb_add_gtest(report_test SOURCES report_test.cpp
             LIBS wb_report wb_runner wb_runner_test_fakes)
wb_add_gtest(table_format_test SOURCES table_format_test.cpp LIBS wb_report)
# bench compare: the Mann–Whitney U test and comparisons of code versions and databases.
wb_add_gtest(compare_test SOURCES compare_test.cpp LIBS wb_report wb_runner wb_runner_test_fakes)
wb_add_gtest(plots_test SOURCES plots_test.cpp
             LIBS wb_report wb_runner wb_runner_test_fakes)
# The HTML page test keeps its headless-Chromium screenshot here (a CI artefact).
wb_add_gtest(html_report_test SOURCES html_report_test.cpp
             LIBS wb_report wb_runner wb_runner_test_fakes)
target_compile_definitions(html_report_test
                           PRIVATE WB_ARTIFACT_DIR="${CMAKE_BINARY_DIR}/artifacts")
# GCC 12 at -O1 with the sanitizers reports std::function inside <regex> as maybe-uninitialized
# (a false positive in libstdc++'s regex compiler, not in these tests); these two tests read
# generated scripts and pages with std::regex.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(plots_test PRIVATE -Wno-maybe-uninitialized)
  target_compile_options(html_report_test PRIVATE -Wno-maybe-uninitialized)
endif()
