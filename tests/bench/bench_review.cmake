# Session review (issue 12): opening a 1-hour session with its overview, and the
# overview's envelopes.
if(TARGET metrack_io)
  add_executable(bench_review review_bench.cpp)
  target_link_libraries(bench_review PRIVATE metrack_io benchmark::benchmark)
endif()

# The Review workspace's redraws (a GUI build only).
if(TARGET metrack_ui)
  add_executable(bench_review_gui review_gui_bench.cpp)
  target_link_libraries(bench_review_gui PRIVATE metrack_ui benchmark::benchmark)
  target_include_directories(bench_review_gui PRIVATE ${PROJECT_SOURCE_DIR})
endif()
