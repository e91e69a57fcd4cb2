# The Python module `scanfit` and its pytest suite. The package is assembled in build/python/scanfit:
# the extension `_scanfit` beside the package's Python files, so PYTHONPATH=build/python imports it
# as an installed package would be imported.

if(NOT SCANFIT_PYTHON)
  if(SCANFIT_BUILD_TESTS AND NOT SCANFIT_SANITIZE AND NOT SCANFIT_FUZZ)
    message(STATUS "scanfit: no Python module (Python 3 with python3-dev and pybind11-dev not found)")
    add_test(NAME python_tests COMMAND ${CMAKE_COMMAND} -E echo
             "python_tests skipped: no Python module was built (install python3-dev pybind11-dev: scripts/install-deps)")
    set_tests_properties(python_tests PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
  endif()
  return()
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "SCANFIT_PYTHON needs Python 3 (python3-dev) and pybind11 (pybind11-dev)")
endif()

set(SCANFIT_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
# NO_EXTRAS: no link-time optimisation of the binding code, which only converts and calls the library.
pybind11_add_module(scanfit_python MODULE NO_EXTRAS src/module.cpp src/convert.cpp src/stages.cpp)
set_target_properties(scanfit_python PROPERTIES OUTPUT_NAME _scanfit LIBRARY_OUTPUT_DIRECTORY ${SCANFIT_PYTHON_DIR}/scanfit)
# src/: the readers' face rules (io/faces.h), which a numpy array of faces follows as a file's faces do.
target_include_directories(scanfit_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(scanfit_python PRIVATE scanfit nlohmann_json::nlohmann_json scanfit_warnings)

set(package_files __init__.py _open3d.py)
set(package_outputs)
foreach(file ${package_files})
  add_custom_command(OUTPUT ${SCANFIT_PYTHON_DIR}/scanfit/${file}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/scanfit/${file}
                             ${SCANFIT_PYTHON_DIR}/scanfit/${file}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scanfit/${file})
  list(APPEND package_outputs ${SCANFIT_PYTHON_DIR}/scanfit/${file})
endforeach()
add_custom_target(scanfit_python_files ALL DEPENDS ${package_outputs})
add_dependencies(scanfit_python scanfit_python_files)

if(SCANFIT_BUILD_TESTS)
  # tests/run.py exits 77 (skipped) with a message where numpy or pytest is missing. No bytecode or
  # pytest cache is written into the source tree.
  add_test(NAME python_tests COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/run.py)
  set_tests_properties(python_tests PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${SCANFIT_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1"
                       SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
