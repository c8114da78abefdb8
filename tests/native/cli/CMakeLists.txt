ramus_add_test(test_cli_derive test_cli_derive.cpp CLI)
