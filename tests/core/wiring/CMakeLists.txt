metrack_add_test(metrack_wiring_core_tests
  SOURCES
    tone_level_test.cpp
    wiring_check_test.cpp
  LIBS metrack_core)
