# asbuilt_update: the update of solid models by local meshes (seed 001 chapters 3–5, issue 22;
# algorithms/update/README.md). CGAL (header-only) stays in the .cpp files; STEP models come
# through the solids target, linked privately.
add_library(asbuilt_update STATIC
  closed_mesh.cpp
  distance_field.cpp
  distance_layer.cpp
)
target_link_libraries(asbuilt_update PUBLIC asbuilt_algorithms
                      PRIVATE asbuilt_model_solids asbuilt_formats CGAL::CGAL TBB::tbb
                              nlohmann_json::nlohmann_json asbuilt_warnings)
