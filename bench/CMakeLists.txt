find_package(benchmark REQUIRED)

# scanfit_bench(NAME SOURCE): a Google Benchmark program in build/bin.
function(scanfit_bench name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE scanfit benchmark::benchmark scanfit_warnings)
endfunction()

scanfit_bench(io_bench io_bench.cpp)
scanfit_bench(neighbors_bench neighbors_bench.cpp)
scanfit_bench(smooth_bench smooth_bench.cpp)
scanfit_bench(analyze_bench analyze_bench.cpp)
target_include_directories(analyze_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # the analytic test shapes
scanfit_bench(stitch_bench stitch_bench.cpp)
scanfit_bench(render_bench render_bench.cpp)
scanfit_bench(segment_mesh_bench segment_mesh_bench.cpp)
scanfit_bench(spline_bench spline_bench.cpp)
# Not Google Benchmarks: the mesh method's regions across poses and remeshes of a part (the
# remesher and poses are the tests'), and a score of a reconstruction against a synthetic truth (peers/reconstruct_peers.sh).
add_executable(reconstruct_score reconstruct_score.cpp)
target_link_libraries(reconstruct_score PRIVATE scanfit fmt::fmt scanfit_warnings)
add_executable(segment_invariance segment_invariance.cpp)
target_link_libraries(segment_invariance PRIVATE scanfit scanfit_warnings)
target_include_directories(segment_invariance PRIVATE ${PROJECT_SOURCE_DIR}/tests)

if(SCANFIT_PEERS)
  add_subdirectory(peers)
endif()
