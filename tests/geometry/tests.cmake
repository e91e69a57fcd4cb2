scanfit_test(geometry_tests geometry/attribute_test.cpp geometry/shape_test.cpp)
