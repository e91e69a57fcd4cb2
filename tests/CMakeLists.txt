find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that read ../shared/data skip (GTEST_SKIP) when it is absent, as in a user's clone.
set(SCANFIT_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data")

# scanfit_test(NAME SOURCES...): one GoogleTest executable, its cases registered with CTest.
function(scanfit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE scanfit GTest::gtest_main fmt::fmt nanoflann::nanoflann scanfit_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE SCANFIT_SHARED_DATA="${SCANFIT_SHARED_DATA}"
                                             SCANFIT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             SCANFIT_BINARY="$<TARGET_FILE:scanfit_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(module core geometry io neighbors fitting analysis smoothing segmentation stitching reconstruction export synthetic render compare cli viewer)
  include(${module}/tests.cmake)
endforeach()
