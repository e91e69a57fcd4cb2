scanfit_test(analysis_tests analysis/curvature_test.cpp analysis/analyze_test.cpp analysis/surface_type_test.cpp)
