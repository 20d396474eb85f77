# Session review (issue 12): opening a 1-hour session with its overview, and the
# overview's envelopes.
add_executable(bench_review review_bench.cpp)
target_link_libraries(bench_review PRIVATE metrack_io benchmark::benchmark)
