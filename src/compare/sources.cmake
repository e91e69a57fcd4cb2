target_sources(scanfit PRIVATE src/compare/aabb_tree.cpp src/compare/compare.cpp)
