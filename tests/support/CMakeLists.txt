# The test kit: helpers the test binaries and the benchmarks share (tests/README.md), so a
# benchmark measures on the same scenes and scores with the same rules as the tests.
add_library(asbuilt_testkit STATIC
  temp_dir.cpp
  run_command.cpp
  child_process.cpp
  server_process.cpp
  numbered_batches.cpp
  ptx_fixture.cpp
  e57_writer.cpp
  e57_test_reader.cpp
  las_test_reader.cpp
  scan_archive.cpp
  archive_dump.cpp
  reader_contents.cpp
  read_only_tree.cpp
  png_file.cpp
  feature_samples.cpp
  sharded_archive.cpp
)
target_link_libraries(asbuilt_testkit PUBLIC asbuilt_engine PRIVATE pugixml::pugixml PNG::PNG asbuilt_warnings)

# Scenes with exact truth for the algorithms (an analytic scan, the detection scorer).
add_library(asbuilt_testkit_scenes STATIC analytic_scan.cpp detect_truth.cpp model_truth.cpp
            mixed_truth.cpp
            station_pair.cpp)
target_link_libraries(asbuilt_testkit_scenes PUBLIC asbuilt_testkit asbuilt_algorithms
                                             asbuilt_simulator PRIVATE asbuilt_warnings)
