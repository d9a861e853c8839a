# asbuilt_mesh: out-of-core traversal and export of mesh layers (seed 000 §4.2).
add_library(asbuilt_mesh STATIC mesh_view.cpp mesh_export.cpp region_file.cpp)
target_link_libraries(asbuilt_mesh PUBLIC asbuilt_points asbuilt_tiles PRIVATE asbuilt_warnings)
