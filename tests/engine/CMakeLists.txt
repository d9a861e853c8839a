asbuilt_test(asbuilt_engine_tests
  SOURCES
    run/progress_test.cpp
    run/archive_lock_test.cpp
    run/first_error_test.cpp
    jobs/parameters_test.cpp
    jobs/job_test.cpp
    tiles/decoded_points_test.cpp
    tiles/scan_reader_test.cpp
    tiles/layer_writer_test.cpp
    tiles/value_layer_pass_test.cpp
    formats/output_file_test.cpp
    formats/point_file_writer_test.cpp
    formats/mesh_file_writer_test.cpp
    formats/mesh_file_reader_test.cpp
    formats/las_file_writer_test.cpp
    formats/e57_file_writer_test.cpp
    ingest/ptx_format_test.cpp
    ingest/ingest_test.cpp
    ingest/source_replace_test.cpp
    ingest/sharded_ingest_test.cpp
    archive/sharded_job_test.cpp
    visit/scheduler_test.cpp
    ingest/ply_format_test.cpp
    ingest/pcd_format_test.cpp
    ingest/xyz_format_test.cpp
    ingest/pts_format_test.cpp
    ingest/unstructured_ingest_test.cpp
    ingest/binned_spacing_test.cpp
    ingest/ply_range_grid_test.cpp
    ingest/e57_format_test.cpp
    ingest/e57_ingest_test.cpp
    ingest/e57_images_test.cpp
    ingest/las_format_test.cpp
    ingest/point_attributes_test.cpp
    ingest/fast_direction_test.cpp
    ingest/text_source_test.cpp
    ingest/record_chunker_test.cpp
    ingest/band_cutter_test.cpp
    ingest/nominal_angles_test.cpp
    ingest/reader_pass_test.cpp
    ingest/lattice_sink_test.cpp
    imaging/image_orientation_test.cpp
    imaging/cell_window_cache_test.cpp
    imaging/image_render_test.cpp
    imaging/stored_overview_test.cpp
    points/point_query_test.cpp
    points/point_export_test.cpp
  LIBS asbuilt_engine asbuilt_testkit asbuilt_testkit_scenes nlohmann_json::nlohmann_json PNG::PNG)

# Exported PCD files read by PCL's own loaders (pcl::io::loadPCDFile into PointXYZRGB, PointXYZL
# and PCLPointCloud2), as the tools users open them with: PCL headers in this binary only.
find_package(PCL 1.13 QUIET COMPONENTS common io)
if(NOT PCL_FOUND)
  message(FATAL_ERROR "the tests need PCL's common and io libraries (libpcl-dev): run tools/setup, "
                      "or configure with -DASBUILT_BUILD_TESTS=OFF")
endif()
asbuilt_test(asbuilt_pcl_interop_tests
  SOURCES formats/pcd_pcl_test.cpp
  LIBS asbuilt_engine asbuilt_testkit ${PCL_LIBRARIES})
target_include_directories(asbuilt_pcl_interop_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# The query API: its own test binary (client and server are libraries of their own).
add_subdirectory(api)
