cmake_minimum_required(VERSION 3.20)
project(scanfit VERSION 0.1.0 LANGUAGES CXX)

option(SCANFIT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SCANFIT_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SCANFIT_PEERS "Build comparison benchmarks against PCL/CGAL/Open3D (needs those packages)" OFF)
option(SCANFIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SCANFIT_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(SCANFIT_VIEWER "Embed the browser viewer of `scanfit view` (bundled from node_modules at build time)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The Python module (python/), on by default where Python 3 and pybind11 are installed. Not under the
# sanitizers or the fuzzers: an instrumented extension runs only in an interpreter started with
# libasan preloaded (LD_PRELOAD), and LeakSanitizer then reports CPython's own allocations.
set(SCANFIT_PYTHON_DEFAULT OFF)
if(NOT SCANFIT_SANITIZE AND NOT SCANFIT_FUZZ)
  # Debian's interpreter, which has Debian's numpy and pybind11: `python3` on PATH may be another
  # (pyenv, a venv). -DPython3_EXECUTABLE=... chooses one (setup.py passes the one running pip).
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.8 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(SCANFIT_PYTHON_DEFAULT ON)
  endif()
endif()
option(SCANFIT_PYTHON "Build the Python module (python/; needs python3-dev and pybind11-dev)" ${SCANFIT_PYTHON_DEFAULT})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(liblzf REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
# Off-screen OpenGL in software (Mesa llvmpipe): pictures without a window or a GPU.
pkg_check_modules(OSMesa REQUIRED IMPORTED_TARGET osmesa)
# STEP and IGES export, B-rep, tessellation (src/export).
find_package(OpenCASCADE REQUIRED)  # its version file accepts only an exact match

add_library(scanfit_warnings INTERFACE)
# Params structs are filled with designated initializers; the fields left out keep their defaults by design.
target_compile_options(scanfit_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)

if(SCANFIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(scanfit)
if(SCANFIT_PYTHON)
  # The Python module links the library into a shared object. GCC's -fPIC would also let every global
  # function be interposed, which stops inlining across the library's own functions; nothing
  # interposes a static library's symbols, so that is turned off.
  set_target_properties(scanfit PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(scanfit PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
endif()
target_include_directories(scanfit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(scanfit PUBLIC Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json PRIVATE nanoflann::nanoflann fmt::fmt liblzf::liblzf PNG::PNG ${CMAKE_DL_LIBS} scanfit_warnings)
# Only Mesa's headers: src/render/frame.cpp loads the library when it draws (see there why).
target_include_directories(scanfit PRIVATE ${OSMesa_INCLUDE_DIRS})
target_compile_definitions(scanfit PUBLIC SCANFIT_VERSION="${PROJECT_VERSION}")
foreach(module core geometry io neighbors fitting analysis smoothing segmentation stitching reconstruction export synthetic render compare pipeline report viewer)
  include(src/${module}/sources.cmake)
endforeach()

add_subdirectory(apps/scanfit)

if(SCANFIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCANFIT_PYTHON OR SCANFIT_BUILD_TESTS)
  add_subdirectory(python)
endif()
if(SCANFIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SCANFIT_FUZZ)
  add_subdirectory(fuzz)
endif()
