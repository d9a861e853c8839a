# asbuilt_update: updating solid models with local meshes (issue 22, seed 001 chapters 3–5;
# algorithms/update/README.md). OCCT stays in asbuilt_model_solids (linked here), CGAL inside
# this folder's .cpp files.
add_library(asbuilt_update STATIC
  mesh_validity.cpp
  mesh_validity_json.cpp
  mesh_input.cpp
  mesh_solid.cpp
  mesh_measures.cpp
  distance_field.cpp
  distance_layer.cpp
  model_remesh.cpp
  region_closing.cpp
  region_extrusion.cpp
  mesh_output.cpp
  solid_boolean.cpp
  layered_update.cpp
  region_side.cpp
  sector_mesh.cpp
  discrete_contour.cpp
  region_mesh.cpp
  region_layer.cpp
  segment_request.cpp
  solid_update_run.cpp
)
target_link_libraries(asbuilt_update PUBLIC asbuilt_algorithms asbuilt_model_solids asbuilt_storage
                      nlohmann_json::nlohmann_json
                      PRIVATE asbuilt_formats CGAL::CGAL Eigen3::Eigen TBB::tbb asbuilt_warnings)
