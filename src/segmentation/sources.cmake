target_sources(scanfit PRIVATE src/segmentation/segment_points.cpp)
