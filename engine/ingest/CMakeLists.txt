# asbuilt_ingest: scan files into an archive (README.md here): formats/ (one reader per format),
# sources/ (bytes, text and spill files under them), pipeline/ (cells, bands, tiles, the ledger,
# the passes). It owns the parsers' libraries: pugixml (E57 XML) and fast_float (text numbers).
add_library(asbuilt_ingest STATIC
  formats/point_reader.cpp
  formats/point_attributes.cpp
  formats/record_chunker.cpp
  formats/format_detect.cpp
  formats/ptx_format.cpp
  formats/ptx_reader.cpp
  formats/ply_format.cpp
  formats/ply_range_grid.cpp
  formats/pcd_format.cpp
  formats/xyz_format.cpp
  formats/pts_format.cpp
  formats/las_format.cpp
  formats/e57_pages.cpp
  formats/e57_xml.cpp
  formats/e57_vector.cpp
  formats/e57_reader.cpp
  sources/byte_source.cpp
  sources/text_source.cpp
  sources/text_numbers.cpp
  sources/lzf.cpp
  sources/spill_file.cpp
  sources/stdin_spill.cpp
  pipeline/scan_stats.cpp
  pipeline/cloud_frame.cpp
  pipeline/fast_direction.cpp
  pipeline/cell_band.cpp
  pipeline/band_cutter.cpp
  pipeline/nominal_angles.cpp
  pipeline/pinhole_estimate.cpp
  pipeline/spill_groups.cpp
  pipeline/ingest_ledger.cpp
  pipeline/scan_writer.cpp
  pipeline/reader_pass.cpp
  pipeline/band_sink.cpp
  pipeline/lattice_sink.cpp
  pipeline/binned_sink.cpp
  pipeline/lattice_ingest.cpp
  pipeline/binned_ingest.cpp
  pipeline/scan_ingest.cpp
  pipeline/source_replace.cpp
  pipeline/source_ingest.cpp
  ingest.cpp
  sharded_ingest.cpp
)
target_link_libraries(asbuilt_ingest
  PUBLIC asbuilt_run asbuilt_index asbuilt_formats
  PRIVATE asbuilt_tiles TBB::tbb FastFloat::fast_float nlohmann_json::nlohmann_json pugixml::pugixml
          Eigen3::Eigen asbuilt_warnings)
