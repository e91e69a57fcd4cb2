scanfit_test(export_tests export/cad_model_test.cpp)
# The test reads the files back with OCCT's own readers.
target_link_libraries(export_tests PRIVATE ${SCANFIT_OCCT_LIBS})
target_include_directories(export_tests SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
