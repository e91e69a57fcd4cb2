target_sources(scanfit PRIVATE src/stitching/stitch.cpp)
