# asbuilt_archive: what `info` reports and what `verify` checks.
add_library(asbuilt_archive STATIC archive_summary.cpp archive_verify.cpp archive_federation.cpp
  archive_merge.cpp)
target_link_libraries(asbuilt_archive PUBLIC asbuilt_run asbuilt_tiles asbuilt_index PRIVATE asbuilt_warnings)
