target_sources(scanfit PRIVATE src/smoothing/smooth.cpp)
