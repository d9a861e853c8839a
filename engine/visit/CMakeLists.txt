# asbuilt_visit: visitors run tile by tile over scans (the scheduler, job records, the table).
add_library(asbuilt_visit STATIC
  tile_context.cpp
  scheduler.cpp
  visitor_job.cpp
  visitor_registry.cpp
)
target_link_libraries(asbuilt_visit PUBLIC asbuilt_run asbuilt_jobs asbuilt_tiles asbuilt_index
                                    PRIVATE TBB::tbb nlohmann_json::nlohmann_json asbuilt_warnings)
