# Links the method libraries directly (not the catalogue) so the test builds on its own.
wb_add_gtest(erhart_hirche_test SOURCES erhart_hirche_test.cpp
             LIBS wb_method_erhart_hirche wb_method_pseudoinverse)
