lookaround_add_test(test_data test_dataset.cpp)
