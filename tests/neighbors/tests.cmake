scanfit_test(neighbors_tests neighbors/kdtree_test.cpp neighbors/graph_test.cpp neighbors/normals_test.cpp neighbors/growth_test.cpp
                               neighbors/grid_sample_test.cpp neighbors/spacing_test.cpp neighbors/scan_context_test.cpp
                               neighbors/duplicates_test.cpp)
