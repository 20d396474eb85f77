find_package(Qt6 REQUIRED COMPONENTS Test)
metrack_add_test(metrack_ui_tests
  SOURCES live/live_workspace_test.cpp live/live_widgets_test.cpp live/wiring_dialog_test.cpp live/pose_panel_test.cpp characterize/characterize_workspace_test.cpp
    calibrate/calibrate_workspace_test.cpp review/review_workspace_test.cpp shell/soak_stats_test.cpp
    review/compare_dialog_test.cpp review/stride_event_editor_test.cpp
    review/knee_angles_tab_test.cpp
  LIBS metrack_ui Qt6::Test LABEL gui
  ALSO slow "^CalibrateWorkspace\\.TheWholeWizardOnTheSimulatedRig$")
find_program(METRACK_PDFTOTEXT pdftotext)
target_compile_definitions(metrack_ui_tests PRIVATE METRACK_H5PY_PYTHON="${METRACK_H5PY_PYTHON}"
  METRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" METRACK_PDFTOTEXT="${METRACK_PDFTOTEXT}"
  METRACK_CLI="$<TARGET_FILE:metrack>")
add_dependencies(metrack_ui_tests metrack)  # Review's exports against the CLI's files

# The studio at the screen sizes labs have (docs/dev/decisions/0043-layout-at-lab-screen-sizes.md),
# at device pixel ratio 1 and, a program of its own (QT_SCALE_FACTOR is read
# once, by QApplication), 2.
metrack_add_test(metrack_ui_layout_tests
  SOURCES shell/layout_test.cpp LIBS metrack_ui Qt6::Test LABEL gui)
metrack_add_test(metrack_ui_layout_dpr2_tests
  SOURCES shell/layout_test.cpp LIBS metrack_ui Qt6::Test LABEL gui)
target_compile_definitions(metrack_ui_layout_dpr2_tests PRIVATE METRACK_LAYOUT_SCALE=2)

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

# The studio against node-lsl's real liblsl (tests/io/lsl/CMakeLists.txt): Live with a
# reference from an LSL motion-capture stream, and the Stream to LSL toggle. They open
# discovery and data sockets, so ctest runs them through tests/support/in_private_netns.sh
# (loopback only), with liblsl kept on the machine by tests/io/lsl/lsl_api.cfg.
set(METRACK_LIBLSL ${PROJECT_SOURCE_DIR}/packaging/node-lsl/node_modules/node-lsl/prebuilt/liblsl64.so)
foreach(name_and_source "lsl_tests;live/lsl_reference_live_test.cpp" "lsl_toggle_tests;live/lsl_toggle_test.cpp")
  list(GET name_and_source 0 name)
  list(GET name_and_source 1 source)
  add_executable(metrack_ui_${name} ${source})
  target_link_libraries(metrack_ui_${name} PRIVATE metrack_ui Qt6::Test ${CMAKE_DL_LIBS} GTest::gtest)
  target_include_directories(metrack_ui_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(metrack_ui_${name} PRIVATE METRACK_LIBLSL="${METRACK_LIBLSL}")
  set_target_properties(metrack_ui_${name} PROPERTIES
    CROSSCOMPILING_EMULATOR ${PROJECT_SOURCE_DIR}/tests/support/in_private_netns.sh)
  gtest_discover_tests(metrack_ui_${name} DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "gui;loopback" ENVIRONMENT "LSLAPICFG=${PROJECT_SOURCE_DIR}/tests/io/lsl/lsl_api.cfg"
               TIMEOUT 120)
endforeach()
