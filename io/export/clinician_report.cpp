#include "io/export/clinician_report.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <regex>

#include "core/error.h"
#include "core/pipeline.h"
#include "core/review/frame_quality.h"
#include "core/rig.h"
#include "io/calibration_json.h"
#include "io/jobs/gait.h"
#include "io/normative_band.h"
#include "io/review/annotations.h"
#include "io/rig_json.h"
#include "io/record/session_replay.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_time.h"
#include "io/version.h"

namespace metrack::io {

namespace {

using gait::Leg;

// Frames per window read for the quality figures and the trace: 32768 frames
// of 8 pairs are ~2 MB (as SessionOverview reads).
constexpr std::int64_t kReadWindow = 32768;

// The same hash as core rig_fingerprint() ("fnv1a64:0123456789abcdef"), over
// the calibration JSON exactly as the session stores it: the calibration file
// has no id of its own, and two sessions recorded with the same file get the
// same id.
std::string fnv1a64_id(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64-bit offset basis
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;  // FNV-1a 64-bit prime
  }
  char out[32];
  std::snprintf(out, sizeof out, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return out;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// An event the operator or a recorder marked about lost frames or a coil: the
// session has no dataset for either, so a label is all there is.
bool is_alarm_label(const std::string& label) {
  const std::string l = lower(label);
  for (const char* word : {"overrun", "drop", "coil", "alarm"})
    if (l.find(word) != std::string::npos) return true;
  return false;
}

// "A1 (left shank) - S0 (left thigh)": the knee pair's nodes with their placements.
std::string pair_nodes(const Rig& rig, int pair_index) {
  if (pair_index < 0 || rig.sensors.empty()) return {};
  const std::size_t s = rig.sensors.size();
  const std::size_t a = static_cast<std::size_t>(pair_index) / s;
  const std::size_t n = static_cast<std::size_t>(pair_index) % s;
  if (a >= rig.actuators.size()) return {};
  const auto node = [](const std::string& name, const std::string& placement) {
    return placement.empty() ? name : name + " (" + placement + ")";
  };
  return node(rig.actuators[a].name, rig.actuators[a].placement) + " - " +
         node(rig.sensors[n].name, rig.sensors[n].placement);
}

// The band beside each gait row: the symmetry rows by name and unit (the
// cadence of both legs takes the cadence band), as gait_display_table shows
// their values.
void add_band(ClinicianReport& r, const BandFile& band) {
  r.band_name = band.band.name;
  r.band_title = band.band.title;
  const auto cite = [&r](const gait::BandSource& s) {
    if (std::find(r.band_citations.begin(), r.band_citations.end(), s.citation) ==
        r.band_citations.end())
      r.band_citations.push_back(s.citation);
  };
  for (const gait::ParameterBand& p : band.band.parameters) cite(p.source);
  for (const gait::CurveBand& c : band.band.curves) cite(c.source);
  if (const gait::CurveBand* knee = band.band.curve("knee flexion")) {
    r.knee_flexion_band_mean_deg = knee->mean;
    r.knee_flexion_band_sd_deg = knee->sd;
  }
  for (const auto& row : r.gait_rows) {
    const std::string name = row.empty() ? "" : row[0];
    const std::string unit = row.size() > 1 ? row[1] : "";
    const gait::ParameterBand* b =
        band.band.parameter(name == "cadence, both legs" ? "cadence" : name, unit);
    if (!b) {
      r.gait_row_band.emplace_back();
      r.gait_row_left_mark.push_back(gait::BandMark::kNoValue);
      r.gait_row_right_mark.push_back(gait::BandMark::kNoValue);
      continue;
    }
    r.gait_row_band.push_back(gait_display_number(b->low(), unit) + " to " +
                              gait_display_number(b->high(), unit));
    // The CSV's text back to its number: from_chars reads '.' whatever the
    // locale (the studio runs in the user's); "n/a" gives NaN (no mark).
    const auto value = [](const std::string& text) {
      double v = NAN;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      return ec == std::errc() && end == text.data() + text.size() ? v : NAN;
    };
    r.gait_row_left_mark.push_back(gait::mark_value(*b, value(row.size() > 2 ? row[2] : "")));
    r.gait_row_right_mark.push_back(gait::mark_value(*b, value(row.size() > 3 ? row[3] : "")));
  }
}

ClinicianReport build(const ClinicianReportOptions& o) {
  // A band that does not load costs no reading of the session.
  const BandFile band = load_band(o.band.empty() ? std::string(kDefaultBand) : o.band);
  const SessionReader reader(o.session_path);  // throws naming the file
  (void)session_rig(reader);                   // the one session check (session_replay.h)
  GaitOptions g;
  g.session_path = o.session_path;
  g.left_pair = o.left_pair;
  g.right_pair = o.right_pair;
  // As the CSV export takes them: a non-finite end is an open end.
  const auto end = [](const std::optional<double>& t) {
    return t && std::isfinite(*t) ? t : std::nullopt;
  };
  g.from_s = end(o.from_s);
  g.to_s = end(o.to_s);
  g.static_path = o.static_path;
  const GaitJobResult gait_result = run_gait(g);
  const gait::GaitReport& gr = gait_result.report;
  const SessionLayout& layout = reader.layout();
  const Rig rig = parse_rig(layout.rig_json, o.session_path + ": /rig_json");

  ClinicianReport r;
  // ---- header
  const SessionMetadata& m = reader.metadata();
  r.session_path = o.session_path;
  r.session_name = std::filesystem::path(o.session_path).filename().string();
  r.subject = m.subject;
  r.start_time_utc = m.start_time_utc;
  r.task = m.task;
  r.operator_name = m.operator_name;
  r.notes = m.notes;
  r.source = m.source;
  // The treadmill speed is no metadata field: the simulator names it in the
  // source label ("sim (gait 1 m/s, seed 1, rig seed 1)", io/acquisition/
  // source.cpp), an operator may write it into the task ("walk 1.2 m/s").
  r.speed = speed_in_text(m.source);
  r.speed_origin = r.speed.empty() ? "" : "recording source";
  if (r.speed.empty()) {
    r.speed = speed_in_text(m.task);
    r.speed_origin = r.speed.empty() ? "" : "task";
  }
  if (r.speed.empty()) r.speed = "n/a";
  r.rig_id = rig.rig_id.empty() ? "n/a" : rig.rig_id;
  r.rig_fingerprint = rig_fingerprint(rig);
  r.calibrated = !layout.calibration_json.empty();
  if (r.calibrated) {
    const CalibrationFile cal =
        parse_calibration(layout.calibration_json, o.session_path + ": /calibration_json");
    r.calibration_id = fnv1a64_id(layout.calibration_json);
    r.calibration_method = cal.method;
    r.calibration_rig_fingerprint = cal.rig_fingerprint.empty() ? "n/a" : cal.rig_fingerprint;
  } else {
    r.calibration_id = "none";
  }
  r.recorded_with = m.software_version;
  r.report_version = metrack::io::version_string();
  r.generated_utc = session::utc_now_iso8601();
  r.distances = gait_result.distances;
  const auto li = static_cast<std::size_t>(gait::index(Leg::kLeft));
  const auto ri = static_cast<std::size_t>(gait::index(Leg::kRight));
  r.left_knee_pair = gait_result.knee_pairs.names[li];
  r.right_knee_pair = gait_result.knee_pairs.names[ri];
  r.left_knee_nodes = pair_nodes(rig, gait_result.knee_pairs.indices[li]);
  r.right_knee_nodes = pair_nodes(rig, gait_result.knee_pairs.indices[ri]);
  r.from_s = gait_result.from_s;
  r.to_s = gait_result.to_s;
  r.closed_cleanly = reader.closed_cleanly();
  r.recovered = reader.recovered();
  r.end_reason = reader.end_reason();

  // ---- the trace window. From the middle of the range, not its start: the
  // first frames are still filling the matched filter's window (n/a) and a
  // subject is often still finding the belt's pace; the middle shows the
  // steady walking the parameters describe.
  const double mid_s = 0.5 * (r.from_s + r.to_s);
  r.trace_from_s = std::max(r.from_s, mid_s - 0.5 * kReportTraceSeconds);
  r.trace_to_s = std::min(r.to_s, r.trace_from_s + kReportTraceSeconds);
  const std::array<int, 2> knee = gait_result.knee_pairs.indices;
  r.traces = {{"left", r.left_knee_pair, {}, {}}, {"right", r.right_knee_pair, {}, {}}};

  // ---- data quality over exactly the frames run_gait analysed: from its
  // first to its last frame time, both included; counted as the Review
  // workspace counts it (core/review/frame_quality.h: valid per pair,
  // dropped frames, coil alarms). The studio's off-band coil alarm needs the
  // coil currents, which this report does not read (not in read_frames).
  const std::size_t pairs = layout.pair_names.size();
  review::FrameQualityCounter quality(pairs);
  for (std::int64_t first = 0; first < reader.frame_count(); first += kReadWindow) {
    const SessionWindow w = reader.read_frames(first, kReadWindow);
    if (w.time_s.empty()) break;
    if (w.time_s.front() > r.to_s) break;
    if (w.reason.size() != pairs || w.distance_m.size() != pairs)
      throw Error(o.session_path +
                  ": the per-pair datasets do not match pair_names (a damaged "
                  "session)");
    for (std::size_t f = 0; f < w.time_s.size(); ++f) {
      const double t = w.time_s[f];
      if (!(t >= r.from_s && t <= r.to_s)) continue;
      quality.add([&](std::size_t p) { return w.reason[p][f]; });
      if (t >= r.trace_from_s && t <= r.trace_to_s)
        for (std::size_t k = 0; k < 2; ++k) {
          r.traces[k].time_s.push_back(t);
          r.traces[k].distance_m.push_back(w.distance_m[static_cast<std::size_t>(knee[k])][f]);
        }
    }
  }
  const std::int64_t frames = quality.frames();
  r.dropped_frames = quality.dropped_frames();
  r.coil_silent_frames = quality.coil_silent_frames();
  r.coil_alarms = quality.coil_alarms();
  const std::vector<std::int64_t>& valid = quality.valid_frames();
  if (frames != gait_result.frames)
    throw Error(o.session_path + ": " + std::to_string(frames) + " frames in " +
                std::to_string(r.from_s) + " to " + std::to_string(r.to_s) +
                " s, the gait analysis read " + std::to_string(gait_result.frames) +
                " (a damaged session)");
  r.frames = frames;
  std::int64_t valid_all = 0;
  for (std::size_t p = 0; p < pairs; ++p) {
    const double percent =
        frames > 0 ? 100.0 * static_cast<double>(valid[p]) / static_cast<double>(frames) : 0.0;
    r.quality.push_back({layout.pair_names[p], valid[p], frames, percent});
    valid_all += valid[p];
  }
  r.valid_percent_all = frames > 0 && pairs > 0
                            ? 100.0 * static_cast<double>(valid_all) /
                                  (static_cast<double>(frames) * static_cast<double>(pairs))
                            : 0.0;

  // ---- gait parameters: the CSV's strings.
  const GaitTable table = gait_parameter_table(gait_result);
  r.gait_header = table.header;
  r.gait_rows = table.rows;
  r.gait_display_rows = gait_display_table(gait_result).rows;
  r.uncalibrated_distances = !r.calibrated && r.distances == "measured";
  for (const auto& row : r.gait_rows)
    r.gait_row_not_comparable.push_back(
        gait_row_biased_by_calibration(row.size() > 1 ? row[1] : "", r.uncalibrated_distances));

  add_band(r, band);

  // ---- the knee pairs' curves, each over its own leg's strides.
  for (const Leg leg : gait::kLegs) {
    const gait::LegReport& lr = gr.leg(leg);
    const gait::PairStrides& k = lr.knee();
    r.curves.push_back(
        {gait::to_string(leg), lr.knee_pair, k.range.count, k.curve_mean_m, k.curve_sd_m});
  }
  if (gait_result.has_knee_angles()) {
    r.static_trial = gait_result.static_trial->path;
    for (const Leg leg : gait::kLegs) {
      const gait::AngleStrides& f = gait_result.knee_angles.leg(leg).flexion;
      r.knee_flexion.push_back({gait::to_string(leg), f.range.count, f.curve_mean_deg,
                                f.curve_sd_deg, f.range.count > 0 ? f.range.mean : NAN});
    }
  }

  // ---- events: the session's own within the range, the strides as counts
  // (a 10-minute walk has ~1000; the trace marks those it shows).
  for (const SessionEvent& e : reader.read_events())
    if (e.time_s >= r.from_s && e.time_s <= r.to_s) r.events.push_back({e.time_s, e.label});
  // The review's annotations (docs/user/formats/annotations.md) with them; a range note
  // counts where it overlaps the range.
  for (const Annotation& a : read_annotations(o.session_path, reader.created_utc()))
    if (a.onset_s <= r.to_s && a.onset_s + a.duration_s >= r.from_s)
      r.events.push_back({a.onset_s, "annotation: " + a.label});
  std::stable_sort(r.events.begin(), r.events.end(),
                   [](const ReportEvent& a, const ReportEvent& b) { return a.time_s < b.time_s; });
  for (const ReportEvent& e : r.events)
    if (is_alarm_label(e.label)) r.alarm_events.push_back(e);
  for (const auto& [t, label] : gait_stride_events(gait_result)) {
    (label == "stride left" ? r.stride_events_left : r.stride_events_right) += 1;
    if (t >= r.trace_from_s && t <= r.trace_to_s) r.trace_strides.push_back({t, label});
  }

  r.stride_events_edited = gr.events_edited();
  if (r.stride_events_edited > 0 || !gait_result.stride_edits.empty())
    r.stride_edits_note = stride_edits_line(gait_result);
  r.warnings = gr.warnings;
  if (!r.closed_cleanly)
    r.warnings.insert(r.warnings.begin(),
                      "the session was not closed cleanly (" +
                          (r.end_reason.empty() ? std::string("no end reason") : r.end_reason) +
                          "): the report covers the frames it holds");
  return r;
}

}  // namespace

std::string speed_in_text(const std::string& text) {
  static const std::regex kSpeed(R"(([0-9]+(?:\.[0-9]+)?)\s*(m/s|km/h))", std::regex::icase);
  std::smatch match;
  if (!std::regex_search(text, match, kSpeed)) return {};
  return match[1].str() + " " + lower(match[2].str());
}

bool gait_row_biased_by_calibration(const std::string& csv_unit, bool uncalibrated_distances) {
  // A pair's calibration error is an offset and a gain on its distance: it
  // enters every distance and range of that pair, not the times of its
  // minima (docs/user/formats/exports.md#clinician-report-pdf).
  return uncalibrated_distances && csv_unit == "m";
}

ClinicianReport build_clinician_report(const ClinicianReportOptions& options) {
  if (options.session_path.empty()) throw Error("clinician report: no session given");
  try {
    return build(options);
  } catch (const Error& e) {
    // Every message names the session: most do already (SessionReader,
    // run_gait); a parser deeper down may name only a dataset.
    const std::string what = e.what();
    if (what.find(options.session_path) != std::string::npos) throw;
    throw Error(options.session_path + ": " + what);
  } catch (const std::exception& e) {
    // Not metrack's own (a library's): still one Error that names the file.
    throw Error(options.session_path + ": " + e.what());
  }
}

}  // namespace metrack::io
