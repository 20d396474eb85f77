// metrack compare: two or more gait sessions of one subject, side by side.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/common.h"
#include "core/error.h"
#include "io/export/clinician_report.h"
#include "io/jobs/compare.h"
#include "io/output_file.h"

#ifdef METRACK_HAVE_REPORT
// The comparison page is drawn with Qt (ui/report), in the report plugin.
#include "app/cli/report_loader.h"
#endif

namespace metrack::app {

void add_compare(CLI::App& app, Commands& run) {
  struct State {
    io::CompareOptions compare;
    std::string json, report;
    bool force = false;
  };
  const auto s = std::make_shared<State>();
  auto* cmd = app.add_subcommand(
      "compare",
      "Visits compared: gait parameters of two or more sessions of one subject side by side, "
      "with differences, MDCs and a normative band");
  cmd->add_option("--session", s->compare.session_paths,
                  "HDF5 gait session, one per visit (repeat; the first is the baseline)")
      ->required();
  cmd->add_option("--band", s->compare.band,
                  "Normative band: a built-in name (default, terrier2011-treadmill, "
                  "schwartz2008-free) or a band .json file")
      ->capture_default_str();
  cmd->add_option("--static", s->compare.static_paths,
                  "Static trial (task \"static\") for knee angles: once for every visit, or once "
                  "per --session in order (repeat)");
  cmd->add_option("--left", s->compare.left_pair, "Left knee pair (default: from the rig)");
  cmd->add_option("--right", s->compare.right_pair, "Right knee pair (default: from the rig)");
  cmd->add_option("--json", s->json, "Write everything (per visit, curves) as JSON");
  cmd->add_option("--report", s->report,
                  "Write a PDF: the comparison page, then the last visit's clinician report");
  cmd->add_flag("--force", s->force, "Replace existing output files");

  run.add(cmd, [s, program = run.program]() -> Outcome {
#ifndef METRACK_HAVE_REPORT
    if (!s->report.empty()) throw Error("metrack was built without Qt: no --report");
    (void)program;
#endif
    // Bad outputs are refused before any session is read; no input is overwritten.
    std::vector<std::string> inputs = s->compare.session_paths;
    inputs.insert(inputs.end(), s->compare.static_paths.begin(), s->compare.static_paths.end());
    std::optional<io::OutputFile> json_out;
    if (!s->json.empty())
      json_out.emplace(s->json, inputs, s->force, io::FileKind::kJson, "--json");
#ifdef METRACK_HAVE_REPORT
    const ui::ReportPlugin* plugin = nullptr;
    if (!s->report.empty()) {
      plugin = &report_plugin("metrack compare --report");
      plugin->check_output(s->report, inputs, s->force);
    }
#endif
    const io::CompareResult r = io::run_compare(s->compare);
    std::fputs(io::format_compare(r).c_str(), stdout);
    if (json_out) {
      io::write_text(*json_out, io::compare_json(r));
      json_out->commit();
      std::printf("wrote %s\n", s->json.c_str());
    }
#ifdef METRACK_HAVE_REPORT
    if (plugin) {
      const io::ClinicianReport latest =
          io::build_clinician_report({.session_path = s->compare.session_paths.back(),
                                      .left_pair = s->compare.left_pair,
                                      .right_pair = s->compare.right_pair,
                                      .band = s->compare.band,
                                      .static_path = s->compare.static_paths.empty()
                                                         ? std::string()
                                                         : s->compare.static_paths.back()});
      const int pages = plugin->write_compare_pdf(r, latest, s->report, s->force, program);
      std::printf("wrote %s: %d pages\n", s->report.c_str(), pages);
    }
#endif
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
