metrack_add_test(metrack_gait_tests
  SOURCES
    gait_analysis_test.cpp
    stride_edits_test.cpp
    knee_pairs_test.cpp
    normative_band_test.cpp
    knee_angles_test.cpp
    sim_motion_gait_test.cpp
  LIBS metrack_core)
