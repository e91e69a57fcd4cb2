target_sources(scanfit PRIVATE
  src/analysis/analyze.cpp
  src/analysis/curvature.cpp
  src/analysis/noise.cpp
  src/analysis/percentile.cpp
  src/analysis/sharp_edges.cpp
  src/analysis/surface_type.cpp)
