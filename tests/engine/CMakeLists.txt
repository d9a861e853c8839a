asbuilt_test(asbuilt_engine_tests
  SOURCES
    progress_test.cpp
    ingest/ptx_format_test.cpp
    ingest/ingest_test.cpp
    scheduler_test.cpp
    ingest/ply_format_test.cpp
    ingest/pcd_format_test.cpp
    ingest/xyz_format_test.cpp
    ingest/unstructured_ingest_test.cpp
    ingest/e57_format_test.cpp
    ingest/e57_ingest_test.cpp
    ingest/las_format_test.cpp
    ingest/fast_direction_test.cpp
    ingest/text_source_test.cpp
    image_render_test.cpp
    point_query_test.cpp
  LIBS asbuilt_engine asbuilt_test_support nlohmann_json::nlohmann_json PNG::PNG)

# The query API: its own test binary (client and server are libraries of their own).
add_subdirectory(api)
