#include "app/cli/report_loader.h"

#include "io/plugin_library.h"

namespace metrack::app {

const ui::ReportPlugin& report_plugin(const char* what) {
  using Entry = const ui::ReportPlugin* (*)();
  static const ui::ReportPlugin* const plugin = reinterpret_cast<Entry>(
      io::load_plugin_entry(ui::kReportPluginFile, ui::kReportPluginEntry, what))();
  return *plugin;
}

}  // namespace metrack::app
