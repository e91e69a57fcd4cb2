target_sources(scanfit PRIVATE src/analysis/curvature.cpp)
