scanfit_test(core_tests core/core_test.cpp)
