// metrack export: sessions for other tools: distances CSV, gait parameters
// CSV, Motion-BIDS, clinician report (PDF).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "app/cli/common.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "io/export/bids_export.h"
#include "io/export/clinician_report.h"
#include "io/export/csv_export.h"
#include "io/jobs/gait.h"

#ifdef METRACK_HAVE_REPORT
// The clinician report is drawn with Qt (ui/report), in a plugin loaded only by
// --report: a GUI build only.
#include "app/cli/report_loader.h"
#endif

namespace metrack::app {
namespace {

struct ExportState {
  std::vector<std::string> sessions, authors;
  std::string csv_path, gait_csv, bids_dir, name, report, band, static_path;
  std::vector<std::string> pairs;
  double from = std::nan(""), to = std::nan("");
  bool force = false;
};

// The sessions given: a folder stands for the sessions in it (.h5, in name
// order). One recording is one BIDS session: the same file twice (by another
// path, or through its folder) would become ses-1 and ses-2, so it is refused.
std::vector<std::string> expand_sessions(const std::vector<std::string>& given) {
  std::vector<std::string> sessions;
  for (const auto& s : given) {
    if (!std::filesystem::is_directory(s)) {
      sessions.push_back(s);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& e : std::filesystem::directory_iterator(s))
      if (e.path().extension() == ".h5") found.push_back(e.path().string());
    if (found.empty()) throw Error(s + ": no session (.h5) in this folder");
    std::sort(found.begin(), found.end());
    sessions.insert(sessions.end(), found.begin(), found.end());
  }
  for (std::size_t i = 0; i < sessions.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      std::error_code ec;
      if (std::filesystem::equivalent(sessions[i], sessions[j], ec))
        throw Error("export: --session " + sessions[i] + " is " + sessions[j] +
                    ", given twice: each session is exported once");
    }
  return sessions;
}

void export_distances_csv(const ExportState& s, const std::string& session) {
  io::CsvExportOptions o;
  o.session_path = session;
  o.out_path = s.csv_path;
  o.force = s.force;
  o.pairs = s.pairs;
  if (std::isfinite(s.from)) o.from_s = s.from;
  if (std::isfinite(s.to)) o.to_s = s.to;
  const auto r = io::export_csv(o);
  for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::printf("wrote %s: %lld frames of %zu pairs%s\n", r.path.c_str(),
              static_cast<long long>(r.rows), r.pairs.size(),
              r.reference ? ", with the reference and the error" : "");
}

void export_gait_csv(const ExportState& s, const std::string& session) {
  io::GaitOptions g;
  g.session_path = session;
  if (std::isfinite(s.from)) g.from_s = s.from;
  if (std::isfinite(s.to)) g.to_s = s.to;
  g.static_path = s.static_path;
  const auto r = io::run_gait(g);
  const auto table = io::gait_parameter_table(r);
  std::vector<std::string> inputs{g.session_path};
  if (!g.static_path.empty()) inputs.push_back(g.static_path);
  io::write_csv_table(s.gait_csv, table.header, table.rows, {inputs, s.force});
  std::printf("wrote %s: %zu gait parameters\n", s.gait_csv.c_str(), table.rows.size());
}

#ifdef METRACK_HAVE_REPORT
void export_report(const ExportState& s, const std::string& session, char* program) {
  io::ClinicianReportOptions ro;
  ro.session_path = session;
  if (std::isfinite(s.from)) ro.from_s = s.from;
  if (std::isfinite(s.to)) ro.to_s = s.to;
  if (!s.band.empty()) ro.band = s.band;
  ro.static_path = s.static_path;
  // A missing plugin or a refused output costs no reading: both before the
  // session.
  const ui::ReportPlugin& plugin = report_plugin("metrack export --report");
  std::vector<std::string> inputs{ro.session_path};
  if (!ro.static_path.empty()) inputs.push_back(ro.static_path);
  plugin.check_output(s.report, inputs, s.force);
  const auto report = io::build_clinician_report(ro);
  const int pages = plugin.write_pdf(report, s.report, s.force, program);
  for (const auto& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::printf("wrote %s: %d pages\n", s.report.c_str(), pages);
}
#endif

void export_bids(const ExportState& s, const std::vector<std::string>& sessions) {
  io::BidsExportOptions o;
  o.out_dir = s.bids_dir;
  o.force = s.force;
  o.dataset_name = s.name;
  o.authors = s.authors;
  // Each session read once: its frames, stride events and annotations.
  std::vector<std::string> notes;
  for (const auto& path : sessions)
    o.sessions.push_back(io::bids_session_input(path, &notes, s.static_path));
  for (const auto& w : notes) std::fprintf(stderr, "warning: %s\n", w.c_str());
  const auto r = io::export_bids(o);
  for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::printf("wrote %s: Motion-BIDS dataset of %zu sessions, %zu files\n", r.out_dir.c_str(),
              r.sessions.size(), r.files.size());
}

}  // namespace

void add_export(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  const auto s = std::make_shared<ExportState>();
  auto* export_cmd = app.add_subcommand(
      "export",
      "Sessions for other tools: distances CSV, gait parameters CSV, Motion-BIDS, clinician "
      "report (PDF)");
  export_cmd
      ->add_option("--session", s->sessions,
                   "HDF5 session, or a folder of sessions (--bids; repeat for several)")
      ->required();
  export_cmd->add_option("--csv", s->csv_path,
                         "Distances CSV to write (docs/user/formats/exports.md)");
  export_cmd->add_option("--gait-csv", s->gait_csv, "Gait parameters CSV to write");
  export_cmd->add_option("--bids", s->bids_dir,
                         "Motion-BIDS dataset folder to write (every session into one dataset)");
  export_cmd->add_option(
      "--report", s->report,
      "Clinician report to write: a PDF of the gait session (docs/user/formats/exports.md)");
  export_cmd->add_option("--band", s->band,
                         "Report: the normative band beside the parameters, a built-in name or a "
                         "band .json file (default: default)");
  export_cmd->add_option("--pairs", s->pairs, "Pairs of the CSV, in this order (default: all)")
      ->delimiter(',');
  export_cmd->add_option("--from", s->from, "CSV, gait CSV, report: from this session time, s")
      ->check(plausible(range::kTimeS));
  export_cmd->add_option("--to", s->to, "CSV, gait CSV, report: to this session time, s")
      ->check(plausible(range::kTimeS));
  export_cmd->add_option("--name", s->name, "BIDS: the dataset's name");
  export_cmd->add_option("--author,--authors", s->authors,
                         "BIDS: the dataset's authors (one per value; repeat or list several)");
  export_cmd->add_option("--static", s->static_path,
                         "Static trial (task \"static\", same subject and rig): knee angles in "
                         "the gait CSV, the BIDS channels and the report");
  export_cmd->add_flag("--force", s->force, "Replace existing output files");

  run.add(export_cmd, [s, program = run.program]() -> Outcome {
    if (s->csv_path.empty() && s->gait_csv.empty() && s->bids_dir.empty() && s->report.empty())
      throw Error("export: give --csv, --gait-csv, --bids or --report");
#ifndef METRACK_HAVE_REPORT
    // Refused before any other export of the run is written.
    if (!s->report.empty()) throw Error("metrack was built without Qt: no --report");
#endif
    const std::vector<std::string> sessions = expand_sessions(s->sessions);
    if ((!s->csv_path.empty() || !s->gait_csv.empty() || !s->report.empty()) &&
        sessions.size() != 1)
      throw Error("export: --csv, --gait-csv and --report take one session (" +
                  std::to_string(sessions.size()) + " given); --bids takes several");
    if (!s->csv_path.empty()) export_distances_csv(*s, sessions.front());
    if (!s->gait_csv.empty()) export_gait_csv(*s, sessions.front());
#ifdef METRACK_HAVE_REPORT
    if (!s->report.empty()) export_report(*s, sessions.front(), program);
#else
    (void)program;
#endif
    if (!s->bids_dir.empty()) export_bids(*s, sessions);
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
