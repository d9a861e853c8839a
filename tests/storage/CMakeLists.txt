asbuilt_test(asbuilt_storage_tests
  SOURCES
    status_test.cpp
    byte_size_test.cpp
    tile_key_test.cpp
    column_coding_test.cpp
    blob_codec_test.cpp
    point_tile_test.cpp
    layer_tile_test.cpp
    mesh_tile_test.cpp
    tile_store_test.cpp
    tile_cache_test.cpp
    crash_safety_test.cpp
    multiprocess_test.cpp
    disk_full_test.cpp
    corruption_test.cpp
  LIBS asbuilt_storage asbuilt_engine asbuilt_test_support zstd::libzstd_shared
    PkgConfig::LMDB)
