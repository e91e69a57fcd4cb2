scanfit_test(render_tests render/render_test.cpp render/reflection_test.cpp)
