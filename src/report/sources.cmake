target_sources(scanfit PRIVATE src/report/report.cpp)
