scanfit_test(synthetic_tests synthetic/generate_test.cpp synthetic/panel_test.cpp synthetic/score_test.cpp)
