# asbuilt_engine: running work over archives — ingest pipelines, export, summary, verification,
# progress (and, as they land, the visitor scheduler and the query server).
# Depends on index and storage.
add_library(asbuilt_engine STATIC
  progress.cpp
  archive_summary.cpp
  archive_verify.cpp
  point_export.cpp
  point_query.cpp
  pick_ray.cpp
  tile_context.cpp
  visitor_ledger.cpp
  scheduler.cpp
  visitor_job.cpp
  visitor_registry.cpp
  ingest/text_source.cpp
  ingest/ptx_format.cpp
  ingest/lattice_builder.cpp
  ingest/scan_stats.cpp
  ingest/ingest_ledger.cpp
  ingest/ptx_ingest.cpp
  ingest/byte_source.cpp
  ingest/text_numbers.cpp
  ingest/point_reader.cpp
  ingest/lzf.cpp
  ingest/xyz_format.cpp
  ingest/ply_format.cpp
  ingest/pcd_format.cpp
  ingest/cell_band.cpp
  ingest/cloud_frame.cpp
  ingest/fast_direction.cpp
  ingest/band_sink.cpp
  ingest/spill_file.cpp
  ingest/indexed_ingest.cpp
  ingest/unstructured_ingest.cpp
  ingest/las_format.cpp
  ingest/e57_pages.cpp
  ingest/e57_xml.cpp
  ingest/e57_vector.cpp
  ingest/e57_reader.cpp
  ingest/ingest.cpp
  cell_window.cpp
  image_shading.cpp
  png_writer.cpp
  image_render.cpp
  view_render.cpp
  pick.cpp
  image_pyramid.cpp
  mesh_view.cpp
  mesh_export.cpp
  region_file.cpp
  io_bench.cpp
)
target_link_libraries(asbuilt_engine
  PUBLIC asbuilt_index
  PRIVATE TBB::tbb PNG::PNG FastFloat::fast_float nlohmann_json::nlohmann_json pugixml::pugixml
          asbuilt_warnings)
# Zstd: the raw-decode baseline of `asbuilt bench io` (io_bench.cpp).
target_link_libraries(asbuilt_engine PRIVATE zstd::libzstd_shared)

# The query API (engine/api/README.md): the schema, the client library, the server.
add_subdirectory(api)
