scanfit_test(compare_tests compare/compare_test.cpp compare/mesh_checks_test.cpp)
