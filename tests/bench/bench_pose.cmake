# The pose against its Cramér–Rao bound (docs/dev/architecture.md#pose-bound): a measurement
# program that prints the bound beside each estimator's errors on the knee pairs, and the
# weighted fit's cost per frame (Google Benchmark).
add_executable(bench_pose pose_bound_report.cpp)
target_include_directories(bench_pose PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_pose PRIVATE metrack_core benchmark::benchmark)
