# libFuzzer targets, one per reader (see README.md). Needs clang: -DSCANFIT_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++.
set(SCANFIT_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)

# The library itself carries the coverage instrumentation and the sanitizers, so that libFuzzer
# sees (and ASan checks) the parsers, not only the four-line harnesses.
target_compile_options(scanfit PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
target_link_options(scanfit INTERFACE -fsanitize=address,undefined)

foreach(format ply stl obj off xyz pcd)
  add_executable(fuzz_${format} fuzz_${format}.cpp)
  target_link_libraries(fuzz_${format} PRIVATE scanfit)
  target_compile_options(fuzz_${format} PRIVATE ${SCANFIT_FUZZ_FLAGS})
  target_link_options(fuzz_${format} PRIVATE ${SCANFIT_FUZZ_FLAGS})
endforeach()
