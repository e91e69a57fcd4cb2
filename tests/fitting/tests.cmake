scanfit_test(fitting_tests fitting/height_field_test.cpp)
