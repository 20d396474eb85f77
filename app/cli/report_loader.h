#pragma once
// The clinician report's plugin (ui/report/report_plugin.h), loaded on first
// use by the commands that write a PDF (export --report, compare --report).
// Only in a GUI build (METRACK_HAVE_REPORT).
#include "ui/report/report_plugin.h"

namespace metrack::app {

// Loads metrack-report.so once; throws metrack::Error naming `what` (the
// command and option that needs it) when it cannot.
const ui::ReportPlugin& report_plugin(const char* what);

}  // namespace metrack::app
