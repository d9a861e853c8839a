# asbuilt_model_solids: the B-rep solids of the feature model (OpenCASCADE 7.6, linked privately:
# its headers stay inside this folder's .cpp files) and their exports (STEP assembly, meshes).
add_library(asbuilt_model_solids STATIC
  triangle_mesh.cpp
  mesh_brep.cpp
  solid_vector.cpp
  solid.cpp
  make_solid.cpp
  solid_boolean.cpp
  model_step.cpp
  model_export.cpp
  planar_faces.cpp
)
target_link_libraries(asbuilt_model_solids
  PUBLIC asbuilt_storage
  PRIVATE asbuilt_formats asbuilt_warnings
          TKernel TKMath TKG2d TKG3d TKGeomBase TKGeomAlgo TKBRep TKTopAlgo TKPrim TKBO TKBool
          TKShHealing TKMesh TKOffset TKLCAF TKCAF TKXCAF TKXSBase TKSTEP TKSTEPBase TKXDESTEP)
# OCCT's headers are third-party: no project warnings from them.
target_include_directories(asbuilt_model_solids SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
