# Spatial calibration (DESIGN 4): paper GD and LM on 1 and 8 pairs of 45,000 frames.
add_executable(bench_calibration calibration_bench.cpp)
target_link_libraries(bench_calibration PRIVATE metrack_core benchmark::benchmark)
