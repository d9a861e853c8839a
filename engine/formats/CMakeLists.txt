# asbuilt_formats: the one writer of each output format (points: PLY, PCD, XYZ; meshes: PLY, OBJ,
# OFF) and the output file they write to; shared by the exports and the query client.
add_library(asbuilt_formats STATIC output_file.cpp point_file_writer.cpp mesh_file_writer.cpp)
target_link_libraries(asbuilt_formats PUBLIC asbuilt_storage PRIVATE asbuilt_warnings)
