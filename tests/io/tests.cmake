scanfit_test(io_tests io/ply_test.cpp io/stl_test.cpp io/obj_test.cpp io/off_test.cpp io/xyz_test.cpp io/pcd_test.cpp
             io/format_test.cpp io/real_data_test.cpp io/coordinates_test.cpp)
