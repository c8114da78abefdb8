ramus_add_test(test_word test_word.cpp)
