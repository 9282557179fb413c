add_library(wb_test_support STATIC allocation_counter.cpp canonical_problems.cpp invariants.cpp
            opt_certificate.cpp required_outcomes.cpp)
target_link_libraries(wb_test_support PUBLIC wb_framework wb_methods GTest::gtest)
