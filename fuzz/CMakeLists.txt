# libFuzzer targets (see README.md): one per reader, and fuzz_geometry for the stages. Needs clang:
# -DSCANFIT_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++.
set(SCANFIT_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)

# The library itself carries the coverage instrumentation and the sanitizers, so that libFuzzer
# sees (and ASan checks) the library, not only the harnesses. With SCANFIT_SANITIZE as well (the
# build of `make sanitize-test`), the tests link the same instrumented library, so one build serves
# both; there it has libFuzzer's edge counters only (an increment per branch), not the comparison
# tracing of fuzzer-no-link, which calls a hook at every comparison of the tests' hot loops too.
if(SCANFIT_SANITIZE)
  set(SCANFIT_LIBRARY_COVERAGE -fsanitize-coverage=inline-8bit-counters,pc-table)
else()
  set(SCANFIT_LIBRARY_COVERAGE -fsanitize=fuzzer-no-link)
endif()
target_compile_options(scanfit PRIVATE ${SCANFIT_LIBRARY_COVERAGE} -fsanitize=address,undefined -fno-omit-frame-pointer)
target_link_options(scanfit INTERFACE -fsanitize=address,undefined)

foreach(format ply stl obj off xyz pcd)
  add_executable(fuzz_${format} fuzz_${format}.cpp)
  target_link_libraries(fuzz_${format} PRIVATE scanfit)
  target_compile_options(fuzz_${format} PRIVATE ${SCANFIT_FUZZ_FLAGS})
  target_link_options(fuzz_${format} PRIVATE ${SCANFIT_FUZZ_FLAGS})
endforeach()

# The stages on small adversarial shapes; builds its faces with the readers' FaceBuilder (src/io).
add_executable(fuzz_geometry fuzz_geometry.cpp)
target_link_libraries(fuzz_geometry PRIVATE scanfit scanfit_warnings)
target_include_directories(fuzz_geometry PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(fuzz_geometry PRIVATE ${SCANFIT_FUZZ_FLAGS})
target_link_options(fuzz_geometry PRIVATE ${SCANFIT_FUZZ_FLAGS})

# The targets together: `cmake --build <dir> --target fuzz_targets` (make fuzz, make fuzz-smoke).
add_custom_target(fuzz_targets DEPENDS fuzz_ply fuzz_stl fuzz_obj fuzz_off fuzz_xyz fuzz_pcd fuzz_geometry)
