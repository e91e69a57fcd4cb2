target_sources(scanfit PRIVATE src/core/errors.cpp src/core/parallel.cpp)
