find_package(Qt6 REQUIRED COMPONENTS Test)
metrack_add_test(metrack_ui_tests
  SOURCES live/live_workspace_test.cpp live/wiring_dialog_test.cpp characterize/characterize_workspace_test.cpp
    calibrate/calibrate_workspace_test.cpp review/review_workspace_test.cpp
    review/knee_angles_tab_test.cpp shell/soak_stats_test.cpp
  LIBS metrack_ui Qt6::Test LABEL gui
  ALSO slow "^CalibrateWorkspace\\.TheWholeWizardOnTheSimulatedRig$")
find_program(METRACK_PDFTOTEXT pdftotext)
target_compile_definitions(metrack_ui_tests PRIVATE METRACK_H5PY_PYTHON="${METRACK_H5PY_PYTHON}"
  METRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" METRACK_PDFTOTEXT="${METRACK_PDFTOTEXT}"
  METRACK_CLI="$<TARGET_FILE:metrack>")
add_dependencies(metrack_ui_tests metrack)  # Review's exports against the CLI's files

# The README's screenshots (a tool, not a test): studio_screenshots OUT_DIR.
add_executable(studio_screenshots studio_screenshots.cpp)
target_link_libraries(studio_screenshots PRIVATE metrack_ui Qt6::Test)
target_include_directories(studio_screenshots PRIVATE ${PROJECT_SOURCE_DIR})

# The clinician report (ui/report): its own program, linking the report
# library and io (for the sessions it reports; not the studio); reads the PDFs back with poppler-utils (packaging/install-deps.sh).
find_program(METRACK_PDFINFO pdfinfo)
metrack_add_test(metrack_report_tests
  SOURCES report/report_test.cpp
  LIBS metrack_report metrack_io Qt6::Test LABEL gui)
target_compile_definitions(metrack_report_tests PRIVATE
  METRACK_PDFTOTEXT="${METRACK_PDFTOTEXT}" METRACK_PDFINFO="${METRACK_PDFINFO}")
