target_sources(metrack_core PRIVATE
  calibration_model.cpp
  fit_result.cpp
  paper_gd.cpp
  levenberg_marquardt.cpp
  metrics.cpp
  time_alignment.cpp
  coverage.cpp
  pose_calibration.cpp
)
