target_sources(scanfit PRIVATE src/pipeline/pipeline.cpp)
