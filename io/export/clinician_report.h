#pragma once
// The clinician report of a gait session (docs/user/formats/exports.md): what the
// one- or two-page PDF shows, as plain strings and numbers. This layer holds
// the data and the numbers only (no Qt); ui/report/report_renderer.h draws it
// and writes the PDF.
//
// The gait parameter rows are gait_parameter_table()'s strings, unchanged:
// the report prints exactly what `metrack export --gait-csv` writes ("numbers
// identical to the CSV"), never a number rounded here.
//
// Reads the session's metadata, events and per-frame results (distances,
// reasons) through SessionReader::read_frames in windows, plus run_gait();
// never the raw samples, field matrices or coil currents.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/gait/normative_band.h"

namespace metrack::io {

// Every member has an initializer, so that designated initializers may
// leave any out ({.session_path = p, .from_s = 5.0}).
struct ClinicianReportOptions {
  std::string session_path = {};
  // The part of the session reported, in session time (s), both ends
  // included; unset, NaN or an infinity = open on that side.
  std::optional<double> from_s = {}, to_s = {};
  // Knee pairs by name ("A1-S0"); empty = from the rig's placements.
  std::string left_pair = {}, right_pair = {};
  // The normative band drawn beside the parameters (io/normative_band.h: a
  // built-in name or a band file); "default" unless chosen.
  std::string band = "default";
  // A static trial of the same subject and rig (io/jobs/static_trial.h):
  // the knee flexion curves become the main figure. Empty = none.
  std::string static_path = {};
};

struct ReportEvent {
  double time_s = 0.0;  // session time
  std::string label;
};

// One pair's share of valid estimates over the reported frames.
struct PairQuality {
  std::string pair;
  std::int64_t valid_frames = 0, frames = 0;
  double valid_percent = 0.0;  // 100 x valid / frames
};

// A stride-normalized curve: mean and SD at 0, 1, ..., 100 % of the stride
// (gait::kCurvePoints points; NaN where no stride is valid).
struct ReportCurve {
  std::string leg;   // "left" or "right": whose strides
  std::string pair;  // the knee pair of that leg
  int strides = 0;   // strides averaged
  std::vector<double> mean_m, sd_m;
};

// Knee flexion over one leg's strides (degrees, flexion positive), mean and
// SD at 0, 1, ..., 100 % (NaN where no stride is valid), and its range of
// motion (mean over strides).
struct ReportAngleCurve {
  std::string leg;  // "left" or "right"
  int strides = 0;
  std::vector<double> mean_deg, sd_deg;
  double range_of_motion_deg = 0.0;
};

// One pair's distance over the trace window; NaN = n/a (a gap in the line).
struct ReportTrace {
  std::string leg;  // "left" / "right" for the knee pairs
  std::string pair;
  std::vector<double> time_s, distance_m;
};

struct ClinicianReport {
  // ---- header
  std::string session_path, session_name;  // name = the file's name, for the footer
  std::string subject, start_time_utc, task, operator_name, notes;
  std::string speed;            // "1 m/s", or "n/a" when neither source nor task names one
  std::string speed_origin;     // "recording source", "task", or ""
  std::string source;           // where the samples came from (metadata.source)
  std::string rig_id;           // rig.json "rig_id", "n/a" when the rig has none
  std::string rig_fingerprint;  // core rig_fingerprint() of the session's rig
  // fnv1a64 of the calibration JSON applied while recording (stored verbatim
  // in the session), "none" for an uncalibrated session; the calibration's
  // method and the fingerprint of the rig it was trained on beside it.
  std::string calibration_id, calibration_method, calibration_rig_fingerprint;
  bool calibrated = false;
  std::string recorded_with;   // metrack version that recorded the session
  std::string report_version;  // metrack version that made this report
  std::string generated_utc;   // when this report was made, ISO-8601 UTC
  std::string distances = "measured";
  std::string left_knee_pair, right_knee_pair;    // "A1-S0"
  std::string left_knee_nodes, right_knee_nodes;  // "A1 (left shank) - S0 (left thigh)"
  double from_s = 0.0, to_s = 0.0;                // first and last frame reported
  std::int64_t frames = 0;

  // ---- data quality, over the reported frames
  std::vector<PairQuality> quality;  // rig pair order
  double valid_percent_all = 0.0;    // over every pair and frame
  // Frames with no samples: every pair "NaN or Inf input" (how the engine
  // writes the frames it dropped on an overrun, see count_quality()).
  std::int64_t dropped_frames = 0;
  // Coil alarms: frames where a pair reports "coil silent", and the stretches
  // of consecutive such frames (one alarm each).
  std::int64_t coil_silent_frames = 0;
  int coil_alarms = 0;
  // Session events within the range whose label names an overrun, a drop, a
  // coil or an alarm (the session has no dataset for either).
  std::vector<ReportEvent> alarm_events;
  bool closed_cleanly = false, recovered = false;
  std::string end_reason;

  // ---- gait parameters: gait_parameter_table(), verbatim
  std::vector<std::string> gait_header;
  std::vector<std::vector<std::string>> gait_rows;  // the gait CSV's strings
  // The same rows as `metrack gait` shows them (gait_display_table): what the
  // report prints; each value the CSV's, rounded.
  std::vector<std::vector<std::string>> gait_display_rows;
  // Per gait row: true where an uncalibrated rig biases it, so that the
  // report marks it "uncalibrated: not comparable" beside its values
  // (docs/user/formats/exports.md#clinician-report-pdf): the session's measured
  // distances are uncalibrated and the row is a distance (unit "m": absolute
  // distances, knee-pair ranges, and the SI of those, since each pair's own
  // bias enters them). Timing rows (s, steps/min) and counts never are. The
  // values stay the CSV's.
  std::vector<bool> gait_row_not_comparable;
  bool uncalibrated_distances = false;  // !calibrated and distances == "measured"

  // ---- the normative band (core/gait/normative_band.h): its name and
  // title, each source once, and per gait row its band ("1.030 to 1.170",
  // display units; "" for a row the band has none for) and where the left
  // and right values lie.
  std::string band_name, band_title;
  std::vector<std::string> band_citations;
  std::vector<std::string> gait_row_band;
  std::vector<gait::BandMark> gait_row_left_mark, gait_row_right_mark;
  // The band's knee flexion curve (gait::kCurvePoints points), drawn behind
  // knee flexion curves; empty mean when the band has none.
  std::vector<double> knee_flexion_band_mean_deg, knee_flexion_band_sd_deg;

  // ---- stride-normalized curves: [0] left knee pair over the left strides,
  // [1] right knee pair over the right strides.
  std::vector<ReportCurve> curves;
  // ---- knee flexion curves ([0] left, [1] right), with a static trial only:
  // then they are the report's main figure and the distance curves are not
  // drawn (docs/user/formats/exports.md#clinician-report-pdf).
  std::vector<ReportAngleCurve> knee_flexion;
  std::string static_trial;  // its path; empty = none

  // ---- 10 s trace of the knee pairs' distances (centred in the range)
  double trace_from_s = 0.0, trace_to_s = 0.0;
  std::vector<ReportTrace> traces;         // [0] left knee pair, [1] right
  std::vector<ReportEvent> trace_strides;  // stride events within the trace

  // ---- events
  std::vector<ReportEvent> events;  // the session's own, within the range, in time order
  int stride_events_left = 0, stride_events_right = 0;
  // Stride events edited by hand and applied (io/review/stride_edits.h); when any, the
  // sentence that says so (stride_edits_line), which the report prints beside the events.
  int stride_events_edited = 0;
  std::string stride_edits_note;

  std::vector<std::string> warnings;  // the gait analysis's, and an unclosed session
};

// Throws metrack::Error naming the session: not a session, truncated or
// damaged, a knee pair it lacks, no frames in [from_s, to_s].
ClinicianReport build_clinician_report(const ClinicianReportOptions& options);

// The trace lasts this long (or the whole range when it is shorter).
inline constexpr double kReportTraceSeconds = 10.0;

// The first "<number> m/s" or "<number> km/h" in `text` ("sim (gait 1 m/s,
// seed 1)" -> "1 m/s"); empty when there is none.
std::string speed_in_text(const std::string& text);

// The rule of gait_row_not_comparable for one row: its unit in the gait CSV
// ("m", "s", "steps/min", "" ...) of a session with or without uncalibrated
// measured distances.
bool gait_row_biased_by_calibration(const std::string& csv_unit, bool uncalibrated_distances);

}  // namespace metrack::io
