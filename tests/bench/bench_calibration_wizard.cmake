# The calibration wizard's own overhead (issue 11): loading and aligning 10 minutes of
# recordings, on one core and on every core.
if(TARGET metrack_io)
  add_executable(bench_calibration_wizard calibration_wizard_bench.cpp)
  target_link_libraries(bench_calibration_wizard PRIVATE metrack_io benchmark::benchmark)
endif()
