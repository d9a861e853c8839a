# The query API's tests: a real server process (asbuilt_api_test_server, the engine's server with
# the tests' visitor and job tables) on loopback, clients in the test process.
add_executable(asbuilt_api_test_server test_server.cpp test_visitor.cpp test_job.cpp)
target_link_libraries(asbuilt_api_test_server
  PRIVATE asbuilt_server nlohmann_json::nlohmann_json asbuilt_warnings)
# A slow consumer of a tile stream, killed by the tests in the middle of it.
add_executable(asbuilt_api_test_client test_client.cpp)
target_link_libraries(asbuilt_api_test_client PRIVATE asbuilt_client asbuilt_warnings)

asbuilt_test(asbuilt_api_tests
  SOURCES
    api_fixture.cpp
    test_visitor.cpp
    test_job.cpp
    access_test.cpp
    api_query_test.cpp
    api_attributes_test.cpp
    hostile_client_test.cpp
    concurrency_test.cpp
    visitor_job_test.cpp
    job_call_test.cpp
    model_call_test.cpp
    pose_call_test.cpp
    federated_api_test.cpp
  LIBS asbuilt_client asbuilt_server asbuilt_engine asbuilt_testkit asbuilt_api_schema
       CapnProto::capnp-rpc CapnProto::kj-async nlohmann_json::nlohmann_json)
target_compile_definitions(asbuilt_api_tests PRIVATE
  ASBUILT_API_TEST_SERVER="$<TARGET_FILE:asbuilt_api_test_server>"
  ASBUILT_API_TEST_CLIENT="$<TARGET_FILE:asbuilt_api_test_client>")
add_dependencies(asbuilt_api_tests asbuilt_api_test_server asbuilt_api_test_client)
