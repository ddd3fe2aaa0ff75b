lookaround_add_test(test_nn test_linear.cpp)
