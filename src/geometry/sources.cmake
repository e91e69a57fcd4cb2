target_sources(scanfit PRIVATE src/geometry/attribute.cpp src/geometry/shape.cpp)
