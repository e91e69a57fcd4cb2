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
target_include_directories(scanfit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(scanfit PUBLIC Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json PRIVATE nanoflann::nanoflann fmt::fmt liblzf::liblzf PNG::PNG ${CMAKE_DL_LIBS} scanfit_warnings)
# Only Mesa's headers: src/render/frame.cpp loads the library when it draws (see there why).
target_include_directories(scanfit PRIVATE ${OSMesa_INCLUDE_DIRS})
target_compile_definitions(scanfit PUBLIC SCANFIT_VERSION="${PROJECT_VERSION}")
foreach(module core geometry io neighbors fitting analysis smoothing segmentation stitching reconstruction export synthetic render compare pipeline viewer)
  include(src/${module}/sources.cmake)
endforeach()

add_subdirectory(apps/scanfit)

if(SCANFIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCANFIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SCANFIT_FUZZ)
  add_subdirectory(fuzz)
endif()
