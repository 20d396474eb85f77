find_package(Qt6 REQUIRED COMPONENTS Test)
metrack_add_test(metrack_ui_tests
  SOURCES main_window_test.cpp characterize_workspace_test.cpp calibrate_workspace_test.cpp
    review_workspace_test.cpp
  LIBS metrack_ui Qt6::Test)
target_compile_definitions(metrack_ui_tests PRIVATE METRACK_H5PY_PYTHON="${METRACK_H5PY_PYTHON}"
  METRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The README's screenshots (a tool, not a test): studio_screenshots OUT_DIR.
add_executable(studio_screenshots studio_screenshots.cpp)
target_link_libraries(studio_screenshots PRIVATE metrack_ui Qt6::Test)
target_include_directories(studio_screenshots PRIVATE ${PROJECT_SOURCE_DIR})
