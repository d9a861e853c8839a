# Benchmarks (Google Benchmark micro-benchmarks and end-to-end runs); tools/bench runs them all.
add_executable(asbuilt_bench_robust_weights robust_weights_bench.cpp)
target_link_libraries(asbuilt_bench_robust_weights PRIVATE asbuilt_algorithms benchmark::benchmark
                                                           asbuilt_warnings)
add_executable(asbuilt_bench_simulator simulator_bench.cpp)
target_link_libraries(asbuilt_bench_simulator PRIVATE asbuilt_simulator asbuilt_warnings)
