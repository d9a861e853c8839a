# asbuilt_tiles: the one way to read and write a scan's tiles (README.md here).
add_library(asbuilt_tiles STATIC
  decoded_points.cpp
  halo_tiles.cpp
  tile_decode.cpp
  scan_reader.cpp
  layer_job_record.cpp
  layer_writer.cpp
  value_layer_pass.cpp
)
target_link_libraries(asbuilt_tiles PUBLIC asbuilt_index asbuilt_storage
                                    PRIVATE nlohmann_json::nlohmann_json asbuilt_warnings)
