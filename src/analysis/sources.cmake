target_sources(scanfit PRIVATE
  src/analysis/curvature.cpp
  src/analysis/percentile.cpp)
