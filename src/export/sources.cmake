target_sources(scanfit PRIVATE src/export/cad_model.cpp src/export/face_mesh.cpp src/export/partition.cpp)
# OpenCASCADE stays private: only src/export includes it, and the public header hides its types.
set(SCANFIT_OCCT_LIBS TKernel TKMath TKG2d TKG3d TKGeomBase TKBRep TKGeomAlgo TKTopAlgo TKShHealing TKMesh TKXSBase
                      TKSTEP TKIGES)
target_link_libraries(scanfit PRIVATE ${SCANFIT_OCCT_LIBS})
target_include_directories(scanfit SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
