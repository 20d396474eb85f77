#pragma once
// `metrack compare` (docs/user/compare.md): two or more gait sessions of one
// subject on one rig, the visits side by side. Per gait parameter: each
// visit's left and right value, each later visit's difference from the
// first, whether that difference exceeds the parameter's minimal detectable
// change (when the band file states one, with its source; otherwise "no
// MDC"), and where each value lies against the normative band
// (core/gait/normative_band.h). Per visit: the knee pairs' stride-normalized
// curves, to be overlaid.
//
// The studio's comparison dialog (ui/review/compare_dialog.h) shows
// compare_display_table() and the same curves: the CLI's numbers.
#include <optional>
#include <string>
#include <vector>

#include "io/jobs/gait.h"
#include "io/normative_band.h"

namespace metrack::io {

struct CompareOptions {
  std::vector<std::string> session_paths;  // two or more, the first is the baseline
  std::string band = kDefaultBand;         // a built-in band's name or a band file
  std::string left_pair, right_pair;       // knee pairs by name; empty = from the rig
  // Static trials (io/jobs/static_trial.h) for knee angles: none, one for every visit, or
  // one per visit in session_paths' order. With them each visit gets the knee flexion
  // rows and curves.
  std::vector<std::string> static_paths;
};

struct CompareVisit {
  std::string session_path, session_name;  // name = the file's name
  std::string start_time_utc, task, source;  // the session's metadata
  GaitJobResult gait;
};

// One parameter over the visits (the gait report's symmetry rows, then the
// cadence of both legs, where left and right hold the same value).
struct CompareRow {
  std::string parameter, unit;  // as GaitReport::symmetry names them ("stride time", "s")
  std::vector<double> left, right;  // per visit
  // Per visit: the value minus the first visit's (0 for the first).
  std::vector<double> diff_left, diff_right;
  std::optional<ParameterMdc> mdc;  // nullopt: no MDC is stated for it
  // Per visit: |diff| > MDC; false without an MDC or a value.
  std::vector<bool> exceeds_left, exceeds_right;
  std::optional<gait::ParameterBand> band;  // nullopt: the band has none for it
  std::vector<gait::BandMark> left_mark, right_mark;  // per visit
};

// One visit's stride-normalized curve of one leg (gait::kCurvePoints points).
// Today the knee pair's distance ("knee-pair distance", m). Where the gait
// result carries knee flexion angles, they are added as curves of
// quantity "knee flexion" (deg), and the band's "knee flexion" curve
// (NormativeBand::curve) is drawn behind them.
struct CompareCurve {
  int visit = 0;
  std::string leg, pair;
  std::string quantity, unit;
  int strides = 0;
  std::vector<double> mean, sd;
};

// The table `metrack compare` prints and the studio shows: per parameter and
// leg, each visit's value, then each later visit's difference and its MDC
// verdict, and the band. Strings as `metrack gait` shows values
// (gait_display_table's rounding).
struct CompareTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct CompareResult {
  std::string subject, rig_id, rig_fingerprint;
  std::vector<CompareVisit> visits;
  std::vector<CompareRow> rows;
  CompareTable table;  // compare_display_table(*this), filled by run_compare
  std::vector<CompareCurve> curves;
  BandFile band;
  std::vector<std::string> warnings;
};

// Throws metrack::Error naming the session: fewer than two sessions, one
// given twice, a session that is not one (as run_gait), another subject or
// another rig than the first session's, a band that does not load.
CompareResult run_compare(const CompareOptions& options);

// The table of CompareResult::table, from its rows.
CompareTable compare_display_table(const CompareResult& result);

// The text `metrack compare` prints: the visits, the table, the band and the
// MDC sources.
std::string format_compare(const CompareResult& result);

// Everything as JSON (`metrack compare --json`): n/a values are null.
std::string compare_json(const CompareResult& result);

}  // namespace metrack::io
