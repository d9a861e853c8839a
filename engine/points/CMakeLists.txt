# asbuilt_points: a scan's points back out, and the points of all scans in a box.
add_library(asbuilt_points STATIC point_export.cpp point_query.cpp)
target_link_libraries(asbuilt_points PUBLIC asbuilt_imaging asbuilt_formats PRIVATE TBB::tbb asbuilt_warnings)
