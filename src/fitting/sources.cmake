target_sources(scanfit PRIVATE src/fitting/height_field.cpp src/fitting/curvature.cpp src/fitting/bezier.cpp)
