# asbuilt_update: updating solid models with local meshes (issue 22, seed 001 chapter 4). OCCT
# stays in asbuilt_model_solids (linked here), CGAL inside this folder's .cpp files.
add_library(asbuilt_update STATIC
  mesh_validity.cpp
  mesh_validity_json.cpp
  mesh_input.cpp
  mesh_solid.cpp
)
target_link_libraries(asbuilt_update PUBLIC asbuilt_model_solids asbuilt_storage
                      nlohmann_json::nlohmann_json
                      PRIVATE asbuilt_formats CGAL::CGAL asbuilt_warnings)
