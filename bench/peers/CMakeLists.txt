# Peer comparisons (SCANFIT_PEERS=ON only): scanfit smoothing against CGAL jet smoothing and PCL MLS,
# curvature against CGAL Monge jet fitting, point segmentation against PCL region growing.
# Kept out of the default build so that CI never needs CGAL or PCL.

find_package(CGAL 5.5 REQUIRED)
# CGAL's jet fitting solves its SVD with Eigen, and runs in parallel only when it sees TBB
# (CGAL_LINKED_WITH_TBB); TBB itself was already found by the top level.
include(CGAL_Eigen3_support)
include(CGAL_TBB_support)
# Only the components MLS and region growing need. VTK is an optional dependency of pcl_surface (not
# of MLS), and Debian's VTK config fails on a missing MPI::MPI_C target; skipping it also keeps
# Qt/OpenGL out.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree surface features segmentation)

add_executable(smooth_peers smooth_peers.cpp)
target_include_directories(smooth_peers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(smooth_peers PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(smooth_peers PRIVATE scanfit CGAL::CGAL CGAL::Eigen3_support CGAL::TBB_support
                                           ${PCL_LIBRARIES} fmt::fmt scanfit_warnings)

# Curvature: scanfit's estimate_curvature against CGAL's Monge jet fitting on the analysis tests'
# noisy analytic shapes (needs CGAL only).
add_executable(monge_peers monge_peers.cpp)
target_include_directories(monge_peers PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # the analytic test shapes
target_link_libraries(monge_peers PRIVATE scanfit CGAL::CGAL CGAL::Eigen3_support fmt::fmt scanfit_warnings)

# Point segmentation: scanfit's segment_points against PCL NormalEstimationOMP + RegionGrowing, one
# method per process (segment_peers.sh) so that each peak RSS is its own (needs PCL only).
add_executable(segment_peers segment_peers.cpp)
target_include_directories(segment_peers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(segment_peers PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(segment_peers PRIVATE scanfit ${PCL_LIBRARIES} fmt::fmt scanfit_warnings)
