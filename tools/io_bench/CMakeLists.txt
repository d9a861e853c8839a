# asbuilt_io_bench: `asbuilt bench io`, what this machine's storage and the engine on it sustain.
add_library(asbuilt_io_bench STATIC io_bench.cpp)
target_link_libraries(asbuilt_io_bench PUBLIC asbuilt_run
                                       PRIVATE TBB::tbb zstd::libzstd_shared asbuilt_warnings)
