target_sources(scanfit PRIVATE src/core/errors.cpp src/core/length.cpp src/core/parallel.cpp)
