gd_add_test_suite(test_e2e chain_test.cpp)
add_dependencies(test_e2e validate synthclip track piv)
