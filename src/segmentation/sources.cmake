target_sources(scanfit PRIVATE src/segmentation/segment_points.cpp)
target_sources(scanfit PRIVATE src/segmentation/segment_mesh.cpp)
target_sources(scanfit PRIVATE src/segmentation/growth.cpp)
target_sources(scanfit PRIVATE src/segmentation/segment.cpp)
