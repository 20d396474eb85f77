# metrack_export (io/export): CSV, the Motion-BIDS dataset and the clinician report's numbers
# (docs/user/formats/exports.md). May use io/jobs (and everything below it).
add_library(metrack_export STATIC
  csv_export.cpp
  bids_export.cpp
  clinician_report.cpp)
target_include_directories(metrack_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_export PUBLIC metrack_jobs)
