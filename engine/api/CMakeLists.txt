# The query API (README.md here): the schema other applications compile, the client library,
# and the server. Cap'n Proto RPC stays inside these .cpp files; headers are plain C++.
set(CAPNPC_SRC_PREFIX ${PROJECT_SOURCE_DIR})
set(CAPNPC_OUTPUT_DIR ${PROJECT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${CAPNPC_OUTPUT_DIR})
capnp_generate_cpp(ASBUILT_API_SOURCES ASBUILT_API_HEADERS asbuilt.capnp)

# The generated code of asbuilt.capnp, shared by client and server (one copy per program).
add_library(asbuilt_api_schema STATIC ${ASBUILT_API_SOURCES})
target_include_directories(asbuilt_api_schema SYSTEM PUBLIC ${CAPNPC_OUTPUT_DIR})
target_link_libraries(asbuilt_api_schema PUBLIC CapnProto::capnp)

# The C++ client: depends on Cap'n Proto and the schema only, not on the engine.
add_library(asbuilt_client STATIC client.cpp client_model.cpp)
target_include_directories(asbuilt_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(asbuilt_client
  PRIVATE asbuilt_api_schema CapnProto::capnp-rpc CapnProto::kj-async asbuilt_warnings)

# The server: the engine behind the schema. The visitor and job tables are passed in by its
# caller.
add_library(asbuilt_server STATIC
  worker_pool.cpp
  access.cpp
  render_calls.cpp
  wire_convert.cpp
  tile_stream.cpp
  job_runner.cpp
  model_calls.cpp
  archive_service.cpp
  server.cpp
)
target_link_libraries(asbuilt_server
  PUBLIC asbuilt_engine
  PRIVATE asbuilt_api_schema CapnProto::capnp-rpc CapnProto::kj-async asbuilt_warnings)
