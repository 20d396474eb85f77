#include "io/jobs/gait.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/distances_tsv.h"
#include "io/number_text.h"
#include "io/rig_json.h"
#include "io/record/session_replay.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

namespace {

using gait::Leg;

// "12.345" or "n/a", right-aligned in `width`.
std::string num(double v, int decimals, int width = 10) {
  char buf[64];
  if (std::isnan(v))
    std::snprintf(buf, sizeof buf, "%*s", width, "n/a");
  else
    std::snprintf(buf, sizeof buf, "%*.*f", width, decimals, v);
  return buf;
}

std::string signed_num(double v, int decimals, int width = 10) {
  char buf[64];
  if (std::isnan(v))
    std::snprintf(buf, sizeof buf, "%*s", width, "n/a");
  else
    std::snprintf(buf, sizeof buf, "%+*.*f", width, decimals, v);
  return buf;
}

std::string row(const std::string& label, const std::string& l, const std::string& r,
                const std::string& si) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-30s %s %s %s\n", label.c_str(), l.c_str(), r.c_str(),
                si.c_str());
  return buf;
}

// How `metrack gait` shows a value of `unit` (the report shows it so too):
// distances in cm with 2 decimals, seconds with 3, % with 2, other units
// (steps/min) with 1, counts (no unit) with none.
struct Display {
  double scale;
  int decimals;
  std::string unit;
};
Display display_of(const std::string& unit) {
  if (unit == "m") return {100.0, 2, "cm"};
  if (unit == "s") return {1.0, 3, "s"};
  if (unit == "%") return {1.0, 2, "%"};
  if (unit.empty()) return {1.0, 0, ""};
  return {1.0, 1, unit};
}

double mean_or_nan(const gait::Stats& s) {
  return s.count > 0 ? s.mean : NAN;
}

nlohmann::json stats_json(const gait::Stats& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"sd", s.sd}, {"cv_percent", s.cv_percent}};
}

// The parameters against the band: "stride time (s)  1.050 inside  1.048 inside  band 1.030 to 1.170".
std::string format_band_marks(const gait::GaitReport& g, const BandFile& band) {
  std::string out = "\nnormative band \"" + band.band.name + "\": " + band.band.title +
                    "\n(mean +- 1 SD; outside = below or above)\n";
  char buf[512];
  for (const gait::ParameterMark& m : gait::mark_parameters(g, band.band)) {
    if (!m.band) continue;
    const Display d = display_of(m.unit);
    std::snprintf(buf, sizeof buf, "%-30s %s %-7s %s %-7s band %s to %s\n",
                  (m.parameter + " (" + d.unit + ")").c_str(), num(d.scale * m.left, d.decimals).c_str(),
                  gait::to_string(m.left_mark), num(d.scale * m.right, d.decimals).c_str(),
                  gait::to_string(m.right_mark), num(d.scale * m.band->low(), d.decimals, 0).c_str(),
                  num(d.scale * m.band->high(), d.decimals, 0).c_str());
    out += buf;
  }
  std::vector<std::string> cited;
  const auto cite = [&](const gait::BandSource& s) {
    if (std::find(cited.begin(), cited.end(), s.citation) != cited.end()) return;
    cited.push_back(s.citation);
    out += "  source: " + s.citation + "; " + s.population + "; " + s.speed + "\n";
  };
  for (const gait::ParameterBand& p : band.band.parameters) cite(p.source);
  for (const gait::CurveBand& c : band.band.curves) cite(c.source);
  return out;
}

nlohmann::json source_json(const gait::BandSource& s) {
  return {{"citation", s.citation}, {"population", s.population}, {"speed", s.speed},
          {"data_file", s.data_file}, {"derivation", s.derivation}};
}

nlohmann::json band_marks_json(const gait::GaitReport& g, const BandFile& band) {
  using nlohmann::json;
  json params = json::array();
  for (const gait::ParameterMark& m : gait::mark_parameters(g, band.band)) {
    if (!m.band) continue;
    params.push_back({{"parameter", m.parameter},
                      {"unit", m.unit},
                      {"mean", m.band->mean},
                      {"sd", m.band->sd},
                      {"low", m.band->low()},
                      {"high", m.band->high()},
                      {"left", gait::to_string(m.left_mark)},
                      {"right", gait::to_string(m.right_mark)},
                      {"source", source_json(m.band->source)}});
  }
  json curves = json::array();
  for (const gait::CurveBand& c : band.band.curves)
    curves.push_back({{"curve", c.curve}, {"unit", c.unit}, {"mean", c.mean}, {"sd", c.sd},
                      {"source", source_json(c.source)}});
  return {{"name", band.band.name},
          {"title", band.band.title},
          {"rule", "outside = below mean - 1 SD or above mean + 1 SD"},
          {"parameters", params},
          {"curves", curves}};
}

// The knee angles of frames [a, b) referred to the static trial, and their
// figures over each leg's strides (docs/dev/knee-angles.md).
void add_knee_angles(GaitJobResult& out, const GaitOptions& options, const Rig& rig,
                     const SessionData& data, std::size_t a, std::size_t b) {
  out.static_trial = read_static_trial(options.static_path, rig, data.metadata,
                                       options.session_path, out.knee_pairs);
  for (const std::string& w : out.static_trial->warnings) out.report.warnings.push_back(w);
  gait::KneeAngleReport& ka = out.knee_angles;
  ka.time_s.assign(data.time_s.begin() + static_cast<std::ptrdiff_t>(a),
                   data.time_s.begin() + static_cast<std::ptrdiff_t>(b));
  for (const Leg l : gait::kLegs) {
    const auto i = static_cast<std::size_t>(gait::index(l));
    const auto pair = static_cast<std::size_t>(out.knee_pairs.indices[i]);
    if (pair >= data.pose_rotation.size() ||
        data.pose_rotation[pair].size() != 9 * data.time_s.size())
      throw Error(options.session_path + ": the pose rotations of " + out.knee_pairs.names[i] +
                  " were not read (add_knee_poses)");
    // Smoothed over the whole session, then cut: the range's first and
    // last frames get their neighbours outside it, as the session has them.
    const std::vector<double> all = gait::smoothed_rotations(
        data.pose_rotation[pair], data.layout.sample_rate_hz / data.layout.frame_size);
    const std::vector<double> rot(all.begin() + static_cast<std::ptrdiff_t>(9 * a),
                                  all.begin() + static_cast<std::ptrdiff_t>(9 * b));
    gait::LegKneeAngles& leg = ka.legs[i];
    leg = out.static_trial->legs[i];
    gait::knee_angles_per_frame(leg, rot, gait::actuator_on_thigh(rig, out.knee_pairs.indices[i]));
    const std::vector<gait::Stride>& strides = out.report.legs[i].strides;
    leg.flexion = gait::summarize_angle(ka.time_s, leg.flexion_deg, strides);
    leg.adduction = gait::summarize_angle(ka.time_s, leg.adduction_deg, strides);
    leg.internal_rotation = gait::summarize_angle(ka.time_s, leg.internal_rotation_deg, strides);
    if (leg.neutral_spread_deg > kStaticSpreadWarnDeg) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "the static trial's %s knee pair moved (%.1f deg RMS about its mean): the "
                    "subject did not stand still, so the neutral posture is uncertain",
                    gait::to_string(l), leg.neutral_spread_deg);
      out.report.warnings.push_back(buf);
    }
  }
  const gait::LegKneeAngles& L = ka.leg(Leg::kLeft);
  const gait::LegKneeAngles& R = ka.leg(Leg::kRight);
  const auto add = [&](const char* name, double l, double r) {
    out.report.symmetry.push_back({name, "deg", l, r, gait::symmetry_index_percent(l, r)});
  };
  add("knee flexion max", mean_or_nan(L.flexion.max), mean_or_nan(R.flexion.max));
  add("knee flexion range of motion", mean_or_nan(L.flexion.range), mean_or_nan(R.flexion.range));
}

nlohmann::json angle_json(const gait::AngleStrides& a) {
  return {{"min_deg", stats_json(a.min)},
          {"max_deg", stats_json(a.max)},
          {"range_deg", stats_json(a.range)},
          {"strides_with_gaps", a.strides_with_gaps},
          {"per_stride_min_deg", a.min_deg},
          {"per_stride_max_deg", a.max_deg},
          {"per_stride_range_deg", a.range_deg},
          {"curve_mean_deg", a.curve_mean_deg},
          {"curve_sd_deg", a.curve_sd_deg}};
}

// null without a static trial; else the static trial, the conventions and,
// per leg, each angle over the strides (range of motion, 101-point curves).
nlohmann::json knee_angles_json(const GaitJobResult& r) {
  using nlohmann::json;
  if (!r.static_trial) return nullptr;
  const StaticTrial& st = *r.static_trial;
  json legs = json::object();
  for (const gait::LegKneeAngles& leg : r.knee_angles.legs)
    legs[gait::to_string(leg.leg)] = {{"static_frames", leg.neutral_frames},
                                      {"static_spread_deg", leg.neutral_spread_deg},
                                      {"flexion", angle_json(leg.flexion)},
                                      {"adduction", angle_json(leg.adduction)},
                                      {"internal_rotation", angle_json(leg.internal_rotation)}};
  return {{"static_trial",
           {{"path", st.path},
            {"created_utc", st.created_utc},
            {"subject", st.subject},
            {"rig_fingerprint", st.rig_fingerprint},
            {"frames", st.frames}}},
          {"convention",
           "joint coordinate system (Grood & Suntay 1983), referred to the static trial: flexion "
           "+ (about the thigh's medio-lateral axis), adduction (varus) + (floating axis), "
           "internal rotation + (the shank's long axis); degrees"},
          {"legs", legs}};
}

}  // namespace

std::string stride_edits_line(const GaitJobResult& r) {
  const gait::GaitReport& g = r.report;
  std::string out = "stride events edited by hand: " + std::to_string(g.events_edited());
  std::string legs;
  for (const gait::LegReport& leg : g.legs) {
    std::string parts;
    const auto part = [&](int n, const char* what) {
      if (n == 0) return;
      if (!parts.empty()) parts += ", ";
      parts += std::to_string(n) + " " + what;
    };
    part(leg.events_added, "added");
    part(leg.events_deleted, "deleted");
    part(leg.events_moved, "moved");
    if (parts.empty()) continue;
    if (!legs.empty()) legs += "; ";
    legs += std::string(gait::to_string(leg.leg)) + ": " + parts;
  }
  if (!legs.empty()) out += " (" + legs + ")";
  if (r.stride_edits.size() != static_cast<std::size_t>(g.events_edited()))
    out += " of " + std::to_string(r.stride_edits.size()) + " kept";
  if (!r.stride_edits_file.empty()) out += ", from " + r.stride_edits_file;
  return out;
}

GaitJobResult run_gait(const GaitOptions& options) {
  if (options.from_s && options.to_s && !(*options.from_s < *options.to_s))
    throw Error("gait: --from must be before --to");
  const SessionReader reader(options.session_path);
  (void)session_rig(reader);  // the one session check (session_replay.h)
  // Distances, references and reasons only (not the field matrices or the
  // coil currents): an hour of frames stays small.
  SessionData data = reader.read_frame_results();
  add_knee_poses(options, data);
  return run_gait(options, data);
}

void add_knee_poses(const GaitOptions& options, SessionData& data) {
  if (options.static_path.empty()) return;
  const Rig rig = parse_rig(data.layout.rig_json, options.session_path + ": /rig_json");
  gait::KneePairs kp;
  try {
    kp = gait::choose_knee_pairs(rig, options.left_pair, options.right_pair);
  } catch (const Error& e) {
    throw Error(options.session_path + ": " + e.what());
  }
  const SessionReader reader(options.session_path);
  if (!reader.has_pose())
    throw Error(options.session_path +
                ": holds no pose datasets (recorded before metrack 0.2), so no knee angles");
  std::vector<std::vector<double>> r = reader.read_pose_rotations({kp.indices[0], kp.indices[1]});
  data.pose_rotation.assign(static_cast<std::size_t>(data.layout.pairs()), {});
  for (std::size_t i = 0; i < 2; ++i)
    data.pose_rotation[static_cast<std::size_t>(kp.indices[i])] = std::move(r[i]);
}

GaitJobResult run_gait(const GaitOptions& options, const SessionData& data) {
  if (options.from_s && options.to_s && !(*options.from_s < *options.to_s))
    throw Error("gait: --from must be before --to");
  const Rig rig = parse_rig(data.layout.rig_json, options.session_path + ": /rig_json");
  GaitJobResult out;
  out.session_path = options.session_path;
  out.metadata = data.metadata;
  out.distances = options.reference ? "reference" : "measured";
  try {
    out.knee_pairs = gait::choose_knee_pairs(rig, options.left_pair, options.right_pair);
  } catch (const Error& e) {
    throw Error(options.session_path + ": " + e.what());
  }

  const std::vector<std::string>& names = data.layout.pair_names;
  out.calibrated = !data.layout.calibration_json.empty();
  if (names != pair_names(rig))
    throw Error(options.session_path +
                ": truncated or damaged (its pair_names do not match its rig)");
  const auto& series = options.reference ? data.reference_distance_m : data.distance_m;
  if (options.reference) {
    bool any = false;
    for (const auto& p : series)
      for (double v : p) any = any || !std::isnan(v);
    if (series.size() != names.size() || !any)
      throw Error(options.session_path + ": the session stores no reference distances");
  }

  // The frames within [from_s, to_s].
  const std::vector<double>& t = data.time_s;
  std::size_t a = 0, b = t.size();
  if (options.from_s)
    a = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), *options.from_s) - t.begin());
  if (options.to_s)
    b = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), *options.to_s) - t.begin());
  if (b <= a + 2)
    throw Error(options.session_path + ": no frames to analyse between " +
                (options.from_s ? std::to_string(*options.from_s) : "the start") + " and " +
                (options.to_s ? std::to_string(*options.to_s) : "the end") + " s");
  const auto sub = [&](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(a),
                               v.begin() + static_cast<std::ptrdiff_t>(b));
  };
  gait::GaitInput input;
  input.time_s = sub(t);
  for (std::size_t p = 0; p < names.size(); ++p) input.pairs.push_back({names[p], sub(series[p])});
  input.knee_pair = out.knee_pairs.indices;
  if (options.stride_edits) {
    out.stride_edits = *options.stride_edits;
  } else if (!options.session_path.empty()) {
    out.stride_edits = read_stride_edits(options.session_path, data.created_utc);
    if (!out.stride_edits.empty()) out.stride_edits_file = stride_edits_path(options.session_path);
  }
  input.edits = stride_edits_by_leg(out.stride_edits);
  out.frames = static_cast<std::int64_t>(b - a);
  out.from_s = input.time_s.front();
  out.to_s = input.time_s.back();
  try {
    out.report = gait::analyze_gait(input, options.analysis);
  } catch (const Error& e) {
    throw Error(options.session_path + ": " + e.what());
  }
  if (!options.static_path.empty()) add_knee_angles(out, options, rig, data, a, b);
  return out;
}

std::string format_gait_report(const GaitJobResult& r, const BandFile* band) {
  const gait::GaitReport& g = r.report;
  const gait::LegReport& L = g.leg(Leg::kLeft);
  const gait::LegReport& R = g.leg(Leg::kRight);
  std::string out;
  char buf[512];
  const SessionMetadata& m = r.metadata;
  std::snprintf(buf, sizeof buf, "session %s%s%s%s%s\n", r.session_path.c_str(),
                m.subject.empty() ? "" : (", subject " + m.subject).c_str(),
                m.task.empty() ? "" : (", task \"" + m.task + "\"").c_str(),
                m.source.empty() ? "" : ", source ", m.source.c_str());
  out += buf;
  std::snprintf(
      buf, sizeof buf,
      "%s distances, %.2f s to %.2f s (%lld frames); knee pairs: left %s, right %s (%s)\n",
      r.distances.c_str(), r.from_s, r.to_s, static_cast<long long>(r.frames),
      r.knee_pairs.names[0].c_str(), r.knee_pairs.names[1].c_str(),
      r.knee_pairs.chosen ? "chosen" : "from placements");
  out += buf;
  out +=
      "stride events: the knee-pair distance's minimum (swing-phase knee flexion), not heel "
      "strike\n";
  if (g.events_edited() > 0 || !r.stride_edits.empty()) out += stride_edits_line(r) + "\n";
  if (!r.calibrated && r.distances == "measured")
    out +=
        "note: the distances are uncalibrated: each pair's own bias enters the ranges, so a "
        "left-right SI of a range reflects the two pairs' errors as much as the gait (calibrate "
        "the rig, or --reference)\n";
  out += "\n";

  out += row("parameter", "      left", "     right", "     SI_%");
  const auto counts = [](const gait::LegReport& leg) {
    return std::to_string(leg.strides_cut) + " / " + std::to_string(leg.strides_gap);
  };
  out += row("strides used", num(static_cast<double>(L.strides.size()), 0),
             num(static_cast<double>(R.strides.size()), 0), "");
  char lc[32], rc[32];
  std::snprintf(lc, sizeof lc, "%10s", counts(L).c_str());
  std::snprintf(rc, sizeof rc, "%10s", counts(R).c_str());
  out += row("strides left out (cut / gap)", lc, rc, "");
  for (const gait::Symmetry& s : g.symmetry) {
    const Display d = display_of(s.unit);
    const std::string label = s.parameter + " (" + d.unit + ")";
    out += row(label, num(d.scale * s.left, d.decimals), num(d.scale * s.right, d.decimals),
               signed_num(s.si_percent, 2, 9));
    if (s.parameter == "stride time")
      out += row("stride time SD (s)", num(L.stride_time_s.sd, 3), num(R.stride_time_s.sd, 3), "");
  }
  out += row("step time SD (s)", num(g.step_time_right_to_left_s.sd, 3),
             num(g.step_time_left_to_right_s.sd, 3), "");
  std::snprintf(buf, sizeof buf,
                "\ncadence, both legs: %s steps/min (= 120 / mean stride time)\n"
                "step time: right = left event -> right event, left = right -> left\n"
                "SI = (R - L) / (0.5 (R + L)) x 100; positive: the right value is larger\n",
                num(g.cadence_steps_per_min, 1, 0).c_str());
  out += buf;

  out += "\nrange of motion per pair over each leg's strides (cm, mean +- SD)\n";
  std::snprintf(buf, sizeof buf, "%-8s %-6s %7s %16s %16s %16s\n", "pair", "leg", "strides",
                "min_cm", "max_cm", "range_cm");
  out += buf;
  const auto pm = [](const gait::Stats& s) {
    return num(100 * mean_or_nan(s), 2, 7) + " +-" + num(100 * s.sd, 2, 5);
  };
  for (const gait::LegReport& leg : g.legs)
    for (const gait::PairStrides& p : leg.pairs) {
      std::snprintf(buf, sizeof buf, "%-8s %-6s %7d %s %s %s%s\n", p.pair.c_str(),
                    gait::to_string(leg.leg), p.range.count, pm(p.min).c_str(), pm(p.max).c_str(),
                    pm(p.range).c_str(), p.pair == leg.knee_pair ? "  (knee pair)" : "");
      out += buf;
    }

  if (r.static_trial) {
    out += "\nknee angles (deg, mean +- SD over strides; JCS, referred to the static trial " +
           r.static_trial->path + ")\n";
    std::snprintf(buf, sizeof buf, "%-6s %-18s %7s %16s %16s %16s\n", "leg", "angle", "strides",
                  "min_deg", "max_deg", "range_deg");
    out += buf;
    const auto pmd = [](const gait::Stats& s) {
      return num(mean_or_nan(s), 1, 7) + " +-" + num(s.sd, 1, 5);
    };
    for (const gait::LegKneeAngles& leg : r.knee_angles.legs) {
      const std::pair<const char*, const gait::AngleStrides*> angles[] = {
          {"flexion", &leg.flexion},
          {"adduction", &leg.adduction},
          {"internal rotation", &leg.internal_rotation}};
      for (const auto& [name, a] : angles) {
        std::snprintf(buf, sizeof buf, "%-6s %-18s %7d %s %s %s\n", gait::to_string(leg.leg),
                      name, a->range.count, pmd(a->min).c_str(), pmd(a->max).c_str(),
                      pmd(a->range).c_str());
        out += buf;
      }
    }
    out += "flexion +, adduction (varus) +, internal rotation +\n";
  }

  if (g.trends.size() > 1) {
    out += "\nper-minute trends (left / right)\n";
    std::snprintf(buf, sizeof buf, "%8s %8s %9s %19s %21s %17s\n", "start_s", "end_s", "strides",
                  "stride_time_s", "cadence_steps/min", "knee_range_cm");
    out += buf;
    for (const gait::TrendInterval& ti : g.trends) {
      std::snprintf(buf, sizeof buf, "%8.1f %8.1f %4d/%-4d %s/%s %s/%s %s/%s\n", ti.start_s,
                    ti.end_s, ti.strides[0], ti.strides[1], num(ti.stride_time_s[0], 3, 9).c_str(),
                    num(ti.stride_time_s[1], 3, -9).c_str(),
                    num(ti.cadence_steps_per_min[0], 1, 10).c_str(),
                    num(ti.cadence_steps_per_min[1], 1, -10).c_str(),
                    num(100 * ti.knee_range_m[0], 2, 8).c_str(),
                    num(100 * ti.knee_range_m[1], 2, -8).c_str());
      out += buf;
    }
  }
  if (band) out += format_band_marks(g, *band);
  for (const std::string& w : g.warnings) out += "warning: " + w + "\n";
  return out;
}

std::string gait_report_json(const GaitJobResult& r, const BandFile* band) {
  using nlohmann::json;
  const gait::GaitReport& g = r.report;
  json legs = json::object();
  for (const gait::LegReport& leg : g.legs) {
    json strides = json::array();
    for (const gait::Stride& s : leg.strides) strides.push_back({s.start_s, s.end_s});
    json pairs = json::array();
    for (const gait::PairStrides& p : leg.pairs)
      pairs.push_back({{"pair", p.pair},
                       {"knee_pair", p.pair == leg.knee_pair},
                       {"strides_with_gaps", p.strides_with_gaps},
                       {"min_m", stats_json(p.min)},
                       {"max_m", stats_json(p.max)},
                       {"range_m", stats_json(p.range)},
                       {"per_stride_min_m", p.min_m},
                       {"per_stride_max_m", p.max_m},
                       {"per_stride_range_m", p.range_m},
                       {"curve_mean_m", p.curve_mean_m},
                       {"curve_sd_m", p.curve_sd_m}});
    legs[gait::to_string(leg.leg)] = {{"knee_pair", leg.knee_pair},
                                      {"event_times_s", leg.event_times_s},
                                      {"detected_event_times_s", leg.detected_event_times_s},
                                      {"events_added", leg.events_added},
                                      {"events_deleted", leg.events_deleted},
                                      {"events_moved", leg.events_moved},
                                      {"strides_s", strides},
                                      {"strides_used", leg.strides.size()},
                                      {"strides_cut", leg.strides_cut},
                                      {"strides_gap", leg.strides_gap},
                                      {"period_estimate_s", leg.period_estimate_s},
                                      {"stride_time_s", stats_json(leg.stride_time_s)},
                                      {"cadence_steps_per_min", leg.cadence_steps_per_min},
                                      {"pairs", pairs}};
  }
  json symmetry = json::array();
  for (const gait::Symmetry& s : g.symmetry)
    symmetry.push_back({{"parameter", s.parameter},
                        {"unit", s.unit},
                        {"left", s.left},
                        {"right", s.right},
                        {"si_percent", s.si_percent}});
  json trends = json::array();
  for (const gait::TrendInterval& ti : g.trends)
    trends.push_back(
        {{"start_s", ti.start_s},
         {"end_s", ti.end_s},
         {"strides", {{"left", ti.strides[0]}, {"right", ti.strides[1]}}},
         {"stride_time_s", {{"left", ti.stride_time_s[0]}, {"right", ti.stride_time_s[1]}}},
         {"cadence_steps_per_min",
          {{"left", ti.cadence_steps_per_min[0]}, {"right", ti.cadence_steps_per_min[1]}}},
         {"knee_range_m", {{"left", ti.knee_range_m[0]}, {"right", ti.knee_range_m[1]}}}});
  const SessionMetadata& m = r.metadata;
  const json doc = {
      {"format", "metrack-gait/1"},
      {"session", r.session_path},
      {"metadata",
       {{"subject", m.subject},
        {"task", m.task},
        {"operator", m.operator_name},
        {"notes", m.notes},
        {"start_time_utc", m.start_time_utc},
        {"software_version", m.software_version},
        {"source", m.source}}},
      {"distances", r.distances},
      {"calibrated", r.calibrated},
      {"from_s", r.from_s},
      {"to_s", r.to_s},
      {"frames", r.frames},
      {"knee_pairs",
       {{"left", r.knee_pairs.names[0]},
        {"right", r.knee_pairs.names[1]},
        {"chosen", r.knee_pairs.chosen}}},
      {"stride_event", "minimum of the knee-pair distance (swing-phase knee flexion)"},
      {"stride_events_edited",
       {{"applied", g.events_edited()},
        {"kept", r.stride_edits.size()},
        {"file", r.stride_edits_file}}},
      {"curve_points", gait::kCurvePoints},
      {"cadence_steps_per_min", g.cadence_steps_per_min},
      {"step_time_left_to_right_s", stats_json(g.step_time_left_to_right_s)},
      {"step_time_right_to_left_s", stats_json(g.step_time_right_to_left_s)},
      {"legs", legs},
      {"symmetry", symmetry},
      {"symmetry_definition", "(R - L) / (0.5 (R + L)) x 100"},
      {"trends", trends},
      {"warnings", g.warnings}};
  json full = doc;
  full["knee_angles"] = knee_angles_json(r);
  if (band) full["band"] = band_marks_json(g, *band);
  return full.dump(2) + "\n";
}

GaitTable gait_parameter_table(const GaitJobResult& r) {
  const gait::GaitReport& g = r.report;
  const gait::LegReport& L = g.leg(Leg::kLeft);
  const gait::LegReport& R = g.leg(Leg::kRight);
  const auto text = [](double v) { return format_number(v); };
  GaitTable t;
  t.header = {"parameter", "unit", "left", "right", "symmetry_index_percent"};
  const auto add = [&](const std::string& name, const std::string& unit, double left, double right,
                       double si) {
    t.rows.push_back({name, unit, text(left), text(right), text(si)});
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  add("strides used", "", static_cast<double>(L.strides.size()),
      static_cast<double>(R.strides.size()), nan);
  add("strides cut by the recording's start or end", "", L.strides_cut, R.strides_cut, nan);
  add("strides left out at gaps", "", L.strides_gap, R.strides_gap, nan);
  add("stride events edited by hand", "", L.events_added + L.events_deleted + L.events_moved,
      R.events_added + R.events_deleted + R.events_moved, nan);
  for (const gait::Symmetry& s : g.symmetry)
    add(s.parameter, s.unit, s.left, s.right, s.si_percent);
  add("stride time SD", "s", L.stride_time_s.sd, R.stride_time_s.sd, nan);
  add("step time SD", "s", g.step_time_right_to_left_s.sd, g.step_time_left_to_right_s.sd, nan);
  t.rows.push_back({"cadence, both legs", "steps/min", text(g.cadence_steps_per_min),
                    text(g.cadence_steps_per_min), "n/a"});
  return t;
}

GaitTable gait_display_table(const GaitJobResult& r) {
  GaitTable t = gait_parameter_table(r);
  // from_chars / to_chars: '.' whatever the locale (the studio runs in the
  // user's), as the CSV's own numbers.
  const auto shown = [](const std::string& csv, double scale, int decimals, bool sign) {
    double v = 0.0;
    const auto [end, ec] = std::from_chars(csv.data(), csv.data() + csv.size(), v);
    if (ec != std::errc() || end != csv.data() + csv.size() || !std::isfinite(v)) return csv;
    char buf[64];
    char* p = buf;
    v *= scale;
    if (sign && v >= 0.0) *p++ = '+';
    p = std::to_chars(p, buf + sizeof buf, v, std::chars_format::fixed, decimals).ptr;
    return std::string(buf, p);
  };
  for (auto& row : t.rows) {
    const Display d = display_of(row[1]);
    row[1] = d.unit;
    row[2] = shown(row[2], d.scale, d.decimals, false);
    row[3] = shown(row[3], d.scale, d.decimals, false);
    row[4] = shown(row[4], 1.0, 2, true);
  }
  return t;
}

std::string gait_display_unit(const std::string& csv_unit) {
  return display_of(csv_unit).unit;
}

std::string gait_display_number(double value, const std::string& csv_unit, bool sign) {
  if (!std::isfinite(value)) return "n/a";
  const Display d = display_of(csv_unit);
  char buf[64];
  char* p = buf;
  const double v = value * d.scale;
  if (sign && v >= 0.0) *p++ = '+';
  p = std::to_chars(p, buf + sizeof buf, v, std::chars_format::fixed, d.decimals).ptr;
  return std::string(buf, p);
}

std::vector<std::pair<double, std::string>> gait_stride_events(const GaitJobResult& r) {
  std::vector<std::pair<double, std::string>> out;
  for (const gait::LegReport& leg : r.report.legs)
    for (const double t : leg.event_times_s)
      out.push_back({t, std::string("stride ") + gait::to_string(leg.leg)});
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace metrack::io
