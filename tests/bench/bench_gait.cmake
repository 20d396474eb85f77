# Gait parameters (issue 12): one hour of frames (337,500 at 93.75 Hz, 8 pairs).
add_executable(bench_gait gait_bench.cpp)
target_link_libraries(bench_gait PRIVATE metrack_core benchmark::benchmark)
