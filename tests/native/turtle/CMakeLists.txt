ramus_add_test(test_turtle test_turtle.cpp)
