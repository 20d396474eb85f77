#pragma once
// The clinician report's PDF writer as a plugin, metrack-report.so, for the
// command line: `metrack export --report` loads it (and with it Qt) on first
// use, so that no other command loads Qt
// (docs/dev/decisions/0033-plugins-for-qt-and-portaudio.md). The studio links
// ui/report directly. No Qt in this header.
//
// The plugin is built from the same source as the program that loads it
// (io/plugin_library.h checks), so C++ types cross: each function throws
// metrack::Error exactly as its twin in report_renderer.h does.
#include <string>
#include <vector>

#include "io/export/clinician_report.h"
#include "io/jobs/compare.h"

namespace metrack::ui {

struct ReportPlugin {
  // check_report_output(path, inputs, force)
  void (*check_output)(const std::string& path, const std::vector<std::string>& inputs, bool force);
  // write_report_pdf(report, path, force) inside a QApplication made for this
  // call (off screen unless QT_QPA_PLATFORM names a platform; `program` is its
  // argv[0]); returns report_page_count(report).
  int (*write_pdf)(const io::ClinicianReport& report, const std::string& path, bool force,
                   const char* program);
  // write_compare_pdf(compare, latest, path, force) as write_pdf does
  // (ui/report/report_compare.h); returns its page count.
  int (*write_compare_pdf)(const io::CompareResult& compare, const io::ClinicianReport& latest,
                           const std::string& path, bool force, const char* program);
};

// The plugin's file and its extern "C" entry, which returns the table:
//   const metrack::ui::ReportPlugin* metrack_report_plugin_v1();
inline constexpr char kReportPluginFile[] = "metrack-report.so";
inline constexpr char kReportPluginEntry[] = "metrack_report_plugin_v1";

}  // namespace metrack::ui
