find_package(Qt6 REQUIRED COMPONENTS Test)
metrack_add_test(metrack_ui_tests
  SOURCES main_window_test.cpp
  LIBS metrack_ui Qt6::Test)
