metrack_add_test(metrack_live_tests
  SOURCES
    spectrum_monitor_test.cpp
    channel_health_test.cpp
    coil_monitor_test.cpp
  LIBS metrack_core)
