# The CLI is tested as a user runs it: as a child process of the test.
asbuilt_test(asbuilt_tools_tests
  SOURCES cli_runner.cpp cli_test.cpp ingest_cli_test.cpp simulate_ingest_test.cpp simulator_test.cpp
    image_cli_test.cpp mesh_cli_test.cpp fit_cli_test.cpp pipe_fit_test.cpp
    detect_truth.cpp detect_test.cpp
  LIBS asbuilt_algorithms asbuilt_simulator asbuilt_test_support PkgConfig::LMDB nlohmann_json::nlohmann_json
       PNG::PNG)
# `asbuilt serve` and `asbuilt query` against each other.
target_sources(asbuilt_tools_tests PRIVATE query_cli_test.cpp)
target_compile_definitions(asbuilt_tools_tests PRIVATE ASBUILT_CLI="$<TARGET_FILE:asbuilt>")
add_dependencies(asbuilt_tools_tests asbuilt)
# `asbuilt bench io` (a small run on a scratch directory).
target_sources(asbuilt_tools_tests PRIVATE bench_cli_test.cpp)
