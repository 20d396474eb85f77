# Spatial calibration (DESIGN 4): paper GD and LM on 1 and 8 pairs of 45,000 frames, on
# one core and on every core (std::thread in the benchmark; core/ has no threads).
find_package(Threads REQUIRED)
add_executable(bench_calibration calibration_bench.cpp)
target_link_libraries(bench_calibration PRIVATE metrack_core benchmark::benchmark Threads::Threads)
