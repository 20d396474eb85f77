metrack_add_test(metrack_calibration_tests
  SOURCES
    calibration_model_test.cpp
    paper_gd_test.cpp
    recovery_test.cpp
    metrics_test.cpp
    time_alignment_test.cpp
    coverage_test.cpp
    pose_calibration_test.cpp
  LIBS metrack_core)
