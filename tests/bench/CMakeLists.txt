# Google Benchmark programs: speed is measured here, never in timed tests.
add_executable(bench_frame_engine frame_engine_bench.cpp)
target_link_libraries(bench_frame_engine PRIVATE metrack_core benchmark::benchmark)
target_compile_options(bench_frame_engine PRIVATE -O3)

# Feature benchmarks add themselves (bench_<feature>.cmake beside this file);
# those that need io/ (if(TARGET metrack_io)) are left out of a core-only build.
file(GLOB feature_benches ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cmake)
foreach(f ${feature_benches})
  include(${f})
endforeach()

if(TARGET metrack_io)
  add_executable(bench_engine_latency engine_latency_bench.cpp)
  target_link_libraries(bench_engine_latency PRIVATE metrack_io benchmark::benchmark)
endif()

