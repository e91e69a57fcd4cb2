scanfit_test(compare_tests compare/compare_test.cpp)
