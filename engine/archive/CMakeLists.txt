# asbuilt_archive: what `info` reports, what `verify` checks, the pose history as JSON, the
# federation of shard archives, their merge and the plan of a job over their scans.
add_library(asbuilt_archive STATIC archive_summary.cpp archive_verify.cpp pose_history_json.cpp
  archive_federation.cpp archive_merge.cpp sharded_job.cpp band_fold.cpp shard_check.cpp)
target_link_libraries(asbuilt_archive PUBLIC asbuilt_run asbuilt_tiles asbuilt_index nlohmann_json::nlohmann_json PRIVATE asbuilt_warnings)
