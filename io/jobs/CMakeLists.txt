# metrack_jobs (io/jobs): the jobs the CLI and the studio share (simulate, process, calibrate,
# characterize, record, gait, study, ...), each a function with progress and cancel.
# May use io/acquisition, io/review and io/lsl (and everything below them).
add_library(metrack_jobs STATIC
  simulate.cpp
  process.cpp
  process_batch.cpp
  evaluate.cpp
  characterize_job.cpp
  calibrate.cpp
  calibrate_load.cpp
  calibrate_train.cpp
  calibrate_set.cpp
  calibrate_report.cpp
  study.cpp
  record.cpp
  export_audio.cpp
  gait.cpp
  compare.cpp
  static_trial.cpp
  job_runner.cpp
  lsl_stream.cpp
  lsl_reference.cpp
  lsl_live.cpp
  check_wiring.cpp)
target_include_directories(metrack_jobs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_jobs PUBLIC metrack_acquisition metrack_review_io metrack_lsl)
