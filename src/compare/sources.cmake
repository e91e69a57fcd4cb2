target_sources(scanfit PRIVATE src/compare/aabb_tree.cpp src/compare/compare.cpp src/compare/mesh_checks.cpp)
