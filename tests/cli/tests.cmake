scanfit_test(cli_tests cli/cli_test.cpp cli/fit_stitch_test.cpp cli/segment_test.cpp cli/reconstruct_cli_test.cpp
             cli/view_test.cpp cli/input_checks_test.cpp cli/coordinates_cli_test.cpp cli/interrupt_test.cpp cli/order_test.cpp)
# view_test.cpp reads the page's scene back: gzip, then glTF.
target_link_libraries(cli_tests PRIVATE ZLIB::ZLIB TinyGLTF::TinyGLTF)
add_dependencies(cli_tests scanfit_cli)
