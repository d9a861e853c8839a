# asbuilt_storage: status vocabulary, on-disk key format, blob codec, tile messages, LMDB store,
# tile cache. Cap'n Proto stays private to this library: no public header includes it.
set(CAPNPC_SRC_PREFIX ${PROJECT_SOURCE_DIR})
set(CAPNPC_OUTPUT_DIR ${PROJECT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${CAPNPC_OUTPUT_DIR})
capnp_generate_cpp(ASBUILT_SCHEMA_SOURCES ASBUILT_SCHEMA_HEADERS schema/tiles.capnp schema/model.capnp
  schema/poses.capnp)

add_library(asbuilt_storage STATIC
  status.cpp
  byte_size.cpp
  tile_key.cpp
  blob_codec.cpp
  tile_cache.cpp
  column_coding.cpp
  capnp_support.cpp
  point_tile.cpp
  layer_tile.cpp
  mesh_tile.cpp
  tile_store.cpp
  tile_writer.cpp
  archive_meta.cpp
  image_blob.cpp
  overview_blob.cpp
  feature.cpp
  feature_codec.cpp
  model_validation.cpp
  guarded_commit.cpp
  model_store.cpp
  pose_history.cpp
  version_keys.cpp
  rigid_transform.cpp
  shard_catalogue.cpp
  ${ASBUILT_SCHEMA_SOURCES}
)
target_include_directories(asbuilt_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(asbuilt_storage SYSTEM PRIVATE ${CAPNPC_OUTPUT_DIR})
target_link_libraries(asbuilt_storage
  PUBLIC Threads::Threads
  PRIVATE Eigen3::Eigen CapnProto::capnp zstd::libzstd_shared PkgConfig::XXHASH PkgConfig::LMDB asbuilt_warnings)
