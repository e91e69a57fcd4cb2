target_sources(scanfit PRIVATE src/neighbors/kdtree.cpp src/neighbors/kdtree_build.cpp src/neighbors/graph.cpp src/neighbors/normals.cpp src/neighbors/growth.cpp
                               src/neighbors/grid_sample.cpp src/neighbors/spacing.cpp src/neighbors/scan_context.cpp
                               src/neighbors/duplicates.cpp)
