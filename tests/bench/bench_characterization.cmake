# Characterization fit benchmarks (sweep on one core, all 12 elements on two threads).
add_executable(bench_characterization characterization_bench.cpp)
target_link_libraries(bench_characterization PRIVATE metrack_core benchmark::benchmark)
