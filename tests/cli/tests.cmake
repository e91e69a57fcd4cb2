scanfit_test(cli_tests cli/cli_test.cpp cli/fit_stitch_test.cpp cli/segment_test.cpp cli/reconstruct_cli_test.cpp)
add_dependencies(cli_tests scanfit_cli)
