scanfit_test(fitting_tests fitting/height_field_test.cpp fitting/curvature_test.cpp fitting/bezier_test.cpp
             fitting/spline_test.cpp fitting/surface_test.cpp fitting/primitive_fit_test.cpp)
