// The plugin metrack-report.so (ui/report/report_plugin.h): report_renderer.h
// behind one extern "C" entry, for the command line.
#include "ui/report/report_plugin.h"

#include <QApplication>

#include "io/plugin_entry.h"
#include "ui/report/report_compare.h"
#include "ui/report/report_renderer.h"

namespace {

int write_pdf(const metrack::io::ClinicianReport& report, const std::string& path, bool force,
              const char* program) {
  // QPdfWriter's text needs a QGuiApplication, the plots (QCustomPlot
  // widgets) a QApplication: one for this export only, off screen unless the
  // user asked for a platform, so a headless machine runs it.
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  int qt_argc = 1;
  char* qt_argv[] = {const_cast<char*>(program), nullptr};
  const QApplication qt(qt_argc, qt_argv);
  metrack::ui::write_report_pdf(report, path, force);
  return metrack::ui::report_page_count(report);
}

int write_compare_pdf(const metrack::io::CompareResult& compare,
                      const metrack::io::ClinicianReport& latest, const std::string& path,
                      bool force, const char* program) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  int qt_argc = 1;
  char* qt_argv[] = {const_cast<char*>(program), nullptr};
  const QApplication qt(qt_argc, qt_argv);
  std::vector<std::string> inputs;
  for (const auto& v : compare.visits) inputs.push_back(v.session_path);
  metrack::ui::write_compare_pdf(compare, latest, path, force, inputs);
  return metrack::ui::compare_report_page_count(latest);
}

}  // namespace

METRACK_DEFINE_PLUGIN_BUILD()

METRACK_PLUGIN_EXPORT const metrack::ui::ReportPlugin* metrack_report_plugin_v1() {
  static const metrack::ui::ReportPlugin plugin{&metrack::ui::check_report_output, &write_pdf,
                                                      &write_compare_pdf};
  return &plugin;
}
