# The clinician report (issue 12): its data from a 10-minute session, and its
# PDF. Qt draws the PDF, so a GUI build only.
if(TARGET metrack_report)
  add_executable(bench_report report_bench.cpp)
  target_link_libraries(bench_report PRIVATE metrack_report metrack_io benchmark::benchmark)
  target_include_directories(bench_report PRIVATE ${PROJECT_SOURCE_DIR})
endif()
