#pragma once
// `metrack gait` (docs/dev/architecture.md#gait-analysis): a gait session -> stride events, stride
// and step times, cadence, per-stride ranges of every pair, left-right symmetry and
// per-minute trends (core/gait/gait_analysis.h), as a text table and as JSON.
// Reads the session whole (its per-frame results; no raw samples).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/gait/gait_analysis.h"
#include "core/gait/knee_angles.h"
#include "core/gait/knee_pairs.h"
#include "io/normative_band.h"
#include "io/review/stride_edits.h"
#include "io/jobs/static_trial.h"
#include "io/session_h5/session_types.h"

namespace metrack::io {

struct GaitOptions {
  std::string session_path;
  // Knee pairs (thigh-shank of each leg) by name, e.g. "A1-S0"; empty = found
  // from the rig's placements (core/gait/knee_pairs.h).
  std::string left_pair, right_pair;
  // The part of the session analysed, in session time (s); unset = all.
  std::optional<double> from_s, to_s;
  // Analyse the session's stored reference distances (the simulator's truth,
  // or an imported optical reference) instead of the measured ones.
  bool reference = false;
  // Stride events edited by hand (io/review/stride_edits.h): unset = those kept beside
  // session_path (none without its sidecar); set = these (empty: the detector's events alone).
  std::optional<std::vector<StoredStrideEdit>> stride_edits;
  // A static trial of the same subject and rig (static_trial.h); empty = none,
  // and the result has no knee angles.
  std::string static_path;
  gait::GaitOptions analysis;
};

struct GaitJobResult {
  std::string session_path;
  SessionMetadata metadata;
  gait::KneePairs knee_pairs;
  gait::GaitReport report;
  std::string distances;            // "measured" or "reference"
  bool calibrated = false;          // the session's distances were calibrated when recorded
  double from_s = 0.0, to_s = 0.0;  // first and last frame time analysed
  std::int64_t frames = 0;
  // The stride event edits given to the analysis (report.events_edited() of them applied
  // within from_s..to_s) and where they were read from (empty: given in the options).
  std::vector<StoredStrideEdit> stride_edits;
  std::string stride_edits_file;
  // With GaitOptions::static_path: the static trial and the knee angles of
  // both legs (per frame over the analysed frames, and over each leg's used
  // strides: knee_angles.legs[i].flexion.curve_mean_deg / curve_sd_deg, 101
  // points, and .range, the range of motion in degrees). Without one,
  // static_trial is empty and knee_angles holds no frames.
  std::optional<StaticTrial> static_trial;
  gait::KneeAngleReport knee_angles;
  bool has_knee_angles() const { return static_trial.has_value(); }
};

// Throws metrack::Error naming the session, the pair or the option: a file
// that is no session, a knee pair it lacks, no frames in [from_s, to_s], a
// reference asked of a session without one.
GaitJobResult run_gait(const GaitOptions& options);
// The same on a session read already (e.g. read_session_for_export, so that
// an export reads each session once): its layout, metadata, time_s and
// distance_m (reference_distance_m with options.reference) are used, and with
// options.static_path its pose_rotation of the knee pairs (add_knee_poses);
// options.session_path only names it in messages.
GaitJobResult run_gait(const GaitOptions& options, const SessionData& session);
// Reads the pose rotations of the knee pairs `options` chooses into
// session.pose_rotation (the other pairs' stay empty), which
// read_frame_results leaves out; nothing when options.static_path is empty.
void add_knee_poses(const GaitOptions& options, SessionData& session);

// The table `metrack gait` prints: left vs right with symmetry indices, then
// every pair's range of motion and the per-minute trends; units stated.
// With a band (`--band`): then each parameter's band and where the left and
// right values lie (core/gait/normative_band.h), and the band's citations.
std::string format_gait_report(const GaitJobResult& result, const BandFile* band = nullptr);
// "stride events edited by hand: 3 (left: 1 added, 1 deleted; right: 1 moved), from F": the
// line the table, the clinician report and the Gait tab show when edits exist.
std::string stride_edits_line(const GaitJobResult& result);

// Everything in the report, curves and per-stride values included, as JSON
// text (`metrack gait --json`); n/a values are null.
// With a band: a "band" object with its name, sources and the marks.
std::string gait_report_json(const GaitJobResult& result, const BandFile* band = nullptr);

// The gait parameters as a table (the export's second CSV, `metrack export
// --gait-csv`): one row per parameter with its unit, left, right and SI, the
// same numbers as format_gait_report (unrounded).
struct GaitTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
GaitTable gait_parameter_table(const GaitJobResult& result);
// The same rows as `metrack gait` shows their values (the clinician report's
// table): distances in cm with 2 decimals, seconds with 3, % with 2,
// steps/min with 1, counts with none, SI signed with 2; each the CSV's value
// rounded, "n/a" as there.
GaitTable gait_display_table(const GaitJobResult& result);
// One value of a gait CSV unit ("m", "s", "%", "steps/min", "") as that table
// shows it, and the unit it shows ("cm" for "m"); "n/a" for NaN. `sign`: a
// leading '+' on values >= 0 (differences, SI).
std::string gait_display_unit(const std::string& csv_unit);
std::string gait_display_number(double value, const std::string& csv_unit, bool sign = false);

// Every stride event of both legs as (time in session seconds, label), in
// time order: "stride left" / "stride right" (the knee pair's swing-phase
// minimum), for the BIDS events file; the events edited by hand are among them.
std::vector<std::pair<double, std::string>> gait_stride_events(const GaitJobResult& result);

}  // namespace metrack::io
