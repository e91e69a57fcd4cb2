target_sources(scanfit PRIVATE src/reconstruction/dual_contour.cpp src/reconstruction/local_implicit.cpp
                               src/reconstruction/octree.cpp src/reconstruction/reconstruct.cpp)
