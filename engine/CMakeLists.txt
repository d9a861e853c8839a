# asbuilt_engine: running work over archives — ingest pipelines, export, summary, verification,
# progress (and, as they land, the visitor scheduler and the query server).
# Depends on index and storage.
add_library(asbuilt_engine STATIC
  progress.cpp
  archive_summary.cpp
  archive_verify.cpp
  point_export.cpp
  ingest/text_source.cpp
  ingest/ptx_format.cpp
  ingest/lattice_builder.cpp
  ingest/ingest_ledger.cpp
  ingest/ptx_ingest.cpp
  ingest/ingest.cpp
)
target_link_libraries(asbuilt_engine
  PUBLIC asbuilt_index
  PRIVATE TBB::tbb FastFloat::fast_float nlohmann_json::nlohmann_json asbuilt_warnings)
