# ui: Qt widgets and plots only; no DSP (docs/dev/architecture.md#layers).
find_package(Qt6 REQUIRED COMPONENTS Widgets PrintSupport)
find_package(QCustomPlotQt6 REQUIRED)
set(CMAKE_AUTOMOC ON)
add_library(metrack_ui STATIC
  plots/plot_widget.cpp
  plots/plot_widget.h
  live/distance_grid.cpp
  live/distance_grid.h
  widgets/elided_label.h
  widgets/tile_grid.h
  live/spectrum_view.cpp
  live/spectrum_view.h
  live/coil_panel.cpp
  live/coil_panel.h
  live/health_panel.cpp
  live/health_panel.h
  live/pose_panel.cpp
  live/pose_panel.h
  live/rig_view.cpp
  live/rig_view.h
  live/record_dialog.cpp
  live/record_dialog.h
  live/source_panel.cpp
  live/source_panel.h
  live/wiring_dialog.cpp
  live/wiring_dialog.h
  live/live_workspace.cpp
  live/lsl_reference_panel.cpp
  live/lsl_reference_panel.h
  live/live_recording.cpp
  live/lsl_control.cpp
  live/lsl_control.h
  live/byte_text.h
  live/live_workspace.h
  widgets/fixed_size.h
  shell/workspace.h
  shell/shell_window.cpp
  shell/shell_window.h
  shell/soak_stats.cpp
  shell/soak_stats.h
  characterize/bench_setup_panel.cpp
  characterize/bench_setup_panel.h
  characterize/characterize_workspace.cpp
  characterize/characterize_workspace.h
  calibrate/gated_page.h
  calibrate/calibrate_workspace.cpp
  calibrate/calibrate_workspace.h
  calibrate/calibrate_rig_page.cpp
  calibrate/calibrate_collect_page.cpp
  calibrate/calibrate_align_page.cpp
  calibrate/calibrate_train_page.cpp
  calibrate/calibrate_results_page.cpp
  calibrate/calibrate_save_page.cpp
  review/compare_dialog.cpp
  review/compare_dialog.h
  review/bids_export_dialog.cpp
  review/bids_export_dialog.h
  review/review_colors.h
  review/knee_angles_tab.cpp
  review/knee_angles_tab.h
  review/review_workspace.cpp
  review/review_workspace.h
  review/review_range.cpp
  review/review_jobs.cpp
  review/stride_event_editor.cpp
  review/stride_event_editor.h
)
target_include_directories(metrack_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_ui PUBLIC metrack_io Qt6::Widgets Qt6::PrintSupport
                      PRIVATE QCustomPlotQt6::QCustomPlotQt6)

# The clinician report (docs/user/formats/exports.md): the PDF renderer and its preview dialog, a
# library of its own so that the command line's plugin (`metrack export --report`)
# links it without the studio's widgets.
add_library(metrack_report STATIC
  report/report_renderer.cpp
  report/report_paint.cpp
  report/report_paint.h
  report/report_compare.cpp
  report/report_compare.h
  report/report_pdf.cpp
  report/report_text.h
  report/report_renderer.h
  report/report_preview_dialog.cpp
  report/report_preview_dialog.h
)
target_include_directories(metrack_report PUBLIC ${PROJECT_SOURCE_DIR})
# The report's types are a header (io/export/clinician_report.h); the renderer
# calls io/output_file alone, so the plugin below links no more of io.
target_link_libraries(metrack_report PUBLIC metrack_formats Qt6::Widgets Qt6::PrintSupport
                      PRIVATE QCustomPlotQt6::QCustomPlotQt6)
target_link_libraries(metrack_ui PUBLIC metrack_report)

# metrack-report.so: the PDF writer the command line loads for `export --report`
# (report/report_plugin.h), so that no other command loads Qt.
metrack_add_plugin(metrack-report SOURCES report/report_plugin.cpp LIBS metrack_report)
