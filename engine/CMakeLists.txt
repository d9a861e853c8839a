# asbuilt_engine: archive facade, visitor scheduler, progress (depends on index and storage).
add_library(asbuilt_engine STATIC
  progress.cpp
  archive_summary.cpp
  archive_verify.cpp
)
target_link_libraries(asbuilt_engine PUBLIC asbuilt_index PRIVATE asbuilt_warnings)
