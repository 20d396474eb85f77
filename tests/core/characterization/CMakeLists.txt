metrack_add_test(metrack_characterization_tests
  SOURCES
    stimulus_test.cpp
    sensor_fit_test.cpp
    characterize_test.cpp
    end_to_end_test.cpp
    averaging_test.cpp
    workbench_view_test.cpp
  LIBS metrack_core)
