scanfit_test(smoothing_tests smoothing/smooth_test.cpp)
