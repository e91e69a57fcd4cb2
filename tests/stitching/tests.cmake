scanfit_test(stitching_tests stitching/stitch_test.cpp)
