# asbuilt_formats: the one writer of each output format (points: PLY, PCD, XYZ, LAS 1.4, E57;
# meshes: PLY, OBJ, OFF, STL), the one mesh file reader, the output file they write to, and the
# CRC-32C of E57 pages (which the E57 reader in engine/ingest checks); shared by the exports and
# the query client.
add_library(asbuilt_formats STATIC
  output_file.cpp
  crc32c.cpp
  point_file_writer.cpp
  las_file_writer.cpp
  e57_page_writer.cpp
  e57_file_writer.cpp
  mesh_file_writer.cpp
  mesh_file_reader.cpp)
target_link_libraries(asbuilt_formats PUBLIC asbuilt_storage PRIVATE asbuilt_warnings)
