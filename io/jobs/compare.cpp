#include "io/jobs/compare.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/rig.h"
#include "io/rig_json.h"
#include "io/record/session_replay.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

namespace {

using gait::Leg;

// A session's identity for the one-subject, one-rig rule.
struct Identity {
  std::string subject, rig_id, fingerprint;
};

CompareVisit read_visit(const CompareOptions& o, const std::string& path,
                        const std::string& static_path, Identity& id) {
  const SessionReader reader(path);
  (void)session_rig(reader);  // the one session check (session_replay.h)
  SessionData data = reader.read_frame_results();
  const Rig rig = parse_rig(data.layout.rig_json, path + ": /rig_json");
  id = {data.metadata.subject, rig.rig_id, rig_fingerprint(rig)};
  GaitOptions g;
  g.session_path = path;
  g.left_pair = o.left_pair;
  g.right_pair = o.right_pair;
  g.static_path = static_path;
  add_knee_poses(g, data);
  CompareVisit v;
  v.session_path = path;
  v.session_name = std::filesystem::path(path).filename().string();
  v.start_time_utc = data.metadata.start_time_utc;
  v.task = data.metadata.task;
  v.source = data.metadata.source;
  v.gait = run_gait(g, data);
  return v;
}

// The static trial of visit k: none, the one for all, or its own.
std::string static_path_of(const CompareOptions& o, std::size_t k) {
  if (o.static_paths.empty()) return {};
  return o.static_paths.size() == 1 ? o.static_paths.front() : o.static_paths[k];
}

std::string quoted_or_none(const std::string& s) {
  return s.empty() ? std::string("none recorded") : "\"" + s + "\"";
}

CompareRow make_row(const std::string& parameter, const std::string& unit, const BandFile& band) {
  CompareRow row;
  row.parameter = parameter;
  row.unit = unit;
  if (const ParameterMdc* m = find_mdc(band, parameter, unit)) row.mdc = *m;
  if (const gait::ParameterBand* b = band.band.parameter(parameter, unit)) row.band = *b;
  return row;
}

void add_value(CompareRow& row, double left, double right) {
  row.left.push_back(left);
  row.right.push_back(right);
  const double d_left = left - row.left.front(), d_right = right - row.right.front();
  row.diff_left.push_back(d_left);
  row.diff_right.push_back(d_right);
  const auto exceeds = [&](double d) { return row.mdc && std::isfinite(d) && std::fabs(d) > row.mdc->value; };
  row.exceeds_left.push_back(exceeds(d_left));
  row.exceeds_right.push_back(exceeds(d_right));
  const auto mark = [&](double v) {
    return row.band ? gait::mark_value(*row.band, v) : gait::BandMark::kNoValue;
  };
  row.left_mark.push_back(mark(left));
  row.right_mark.push_back(mark(right));
}

std::string band_text(const CompareRow& row) {
  if (!row.band) return "no band";
  return gait_display_number(row.band->low(), row.unit) + " to " +
         gait_display_number(row.band->high(), row.unit);
}

// "+0.123" and, with an MDC, " > MDC" or " <= MDC".
std::string diff_text(const CompareRow& row, std::size_t k, bool left) {
  const double d = left ? row.diff_left[k] : row.diff_right[k];
  std::string s = gait_display_number(d, row.unit, true);
  if (!row.mdc) return s + " (no MDC)";
  if (!std::isfinite(d)) return s;
  return s + ((left ? row.exceeds_left[k] : row.exceeds_right[k]) ? " (> MDC)" : " (<= MDC)");
}

std::string value_text(const CompareRow& row, std::size_t k, bool left) {
  const double v = left ? row.left[k] : row.right[k];
  const gait::BandMark m = left ? row.left_mark[k] : row.right_mark[k];
  std::string s = gait_display_number(v, row.unit);
  if (m == gait::BandMark::kBelow) s += " (below band)";
  if (m == gait::BandMark::kAbove) s += " (above band)";
  return s;
}

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json source_json(const gait::BandSource& s) {
  return {{"citation", s.citation},
          {"population", s.population},
          {"speed", s.speed},
          {"data_file", s.data_file},
          {"derivation", s.derivation}};
}

}  // namespace

CompareResult run_compare(const CompareOptions& o) {
  if (o.session_paths.size() < 2)
    throw Error("compare: give two or more sessions (--session a.h5 --session b.h5)");
  std::set<std::string> seen;
  for (const std::string& p : o.session_paths) {
    std::error_code ec;
    const std::string key = std::filesystem::weakly_canonical(p, ec).string();
    if (!seen.insert(ec ? p : key).second)
      throw Error("compare: " + p + " is given twice; each visit is a session of its own");
  }
  if (o.static_paths.size() > 1 && o.static_paths.size() != o.session_paths.size())
    throw Error("compare: " + std::to_string(o.static_paths.size()) + " static trials for " +
                std::to_string(o.session_paths.size()) +
                " sessions; give one for every visit, or one per visit in order");
  CompareResult r;
  r.band = load_band(o.band);  // a bad band is refused before any session is read
  Identity first;
  for (std::size_t k = 0; k < o.session_paths.size(); ++k) {
    const std::string& path = o.session_paths[k];
    Identity id;
    r.visits.push_back(read_visit(o, path, static_path_of(o, k), id));
    if (k == 0) {
      first = id;
      continue;
    }
    const std::string& base = o.session_paths.front();
    if (id.subject != first.subject)
      throw Error(path + ": subject " + quoted_or_none(id.subject) + ", but " + base +
                  " is subject " + quoted_or_none(first.subject) +
                  ": compare takes the visits of one subject");
    if (id.fingerprint != first.fingerprint)
      throw Error(path + ": rig " + (id.rig_id.empty() ? "" : "\"" + id.rig_id + "\" ") +
                  id.fingerprint + ", but " + base + " was recorded on rig " +
                  (first.rig_id.empty() ? "" : "\"" + first.rig_id + "\" ") + first.fingerprint +
                  ": compare takes the visits of one subject on one rig");
  }
  r.subject = first.subject;
  r.rig_id = first.rig_id;
  r.rig_fingerprint = first.fingerprint;
  if (r.subject.empty())
    r.warnings.push_back("the sessions record no subject: that they are one person's visits "
                         "is not checked");

  // The parameters: the first visit's symmetry rows (every visit has the same
  // ones, analyze_gait adds them all), then the cadence of both legs.
  for (const gait::Symmetry& s : r.visits.front().gait.report.symmetry)
    r.rows.push_back(make_row(s.parameter, s.unit, r.band));
  r.rows.push_back(make_row("cadence, both legs", "steps/min", r.band));
  if (const gait::ParameterBand* b = r.band.band.parameter("cadence", "steps/min"))
    r.rows.back().band = *b;  // the same band as each leg's cadence
  for (const CompareVisit& v : r.visits) {
    const gait::GaitReport& g = v.gait.report;
    for (std::size_t i = 0; i + 1 < r.rows.size(); ++i) {
      double left = NAN, right = NAN;
      for (const gait::Symmetry& s : g.symmetry)
        if (s.parameter == r.rows[i].parameter && s.unit == r.rows[i].unit)
          left = s.left, right = s.right;
      add_value(r.rows[i], left, right);
    }
    add_value(r.rows.back(), g.cadence_steps_per_min, g.cadence_steps_per_min);
  }

  for (std::size_t k = 0; k < r.visits.size(); ++k)
    for (const Leg leg : gait::kLegs) {
      const gait::LegReport& lr = r.visits[k].gait.report.leg(leg);
      const gait::PairStrides& knee = lr.knee();
      r.curves.push_back({static_cast<int>(k), gait::to_string(leg), lr.knee_pair,
                          "knee-pair distance", "m", knee.range.count, knee.curve_mean_m,
                          knee.curve_sd_m});
      const GaitJobResult& gait = r.visits[k].gait;
      if (gait.has_knee_angles()) {
        const auto& flexion = gait.knee_angles.legs[static_cast<std::size_t>(gait::index(leg))].flexion;
        r.curves.push_back({static_cast<int>(k), gait::to_string(leg), lr.knee_pair, "knee flexion",
                            "deg", flexion.range.count, flexion.curve_mean_deg,
                            flexion.curve_sd_deg});
      }
    }
  for (const CompareVisit& v : r.visits)
    for (const std::string& w : v.gait.report.warnings)
      r.warnings.push_back(v.session_name + ": " + w);
  r.table = compare_display_table(r);
  return r;
}

CompareTable compare_display_table(const CompareResult& r) {
  CompareTable t;
  t.header = {"parameter", "unit", "leg"};
  const std::size_t n = r.visits.size();
  for (std::size_t k = 0; k < n; ++k) t.header.push_back("visit " + std::to_string(k + 1));
  for (std::size_t k = 1; k < n; ++k)
    t.header.push_back("visit " + std::to_string(k + 1) + " - visit 1");
  t.header.push_back("band");
  for (const CompareRow& row : r.rows) {
    const bool both = row.parameter == "cadence, both legs";
    for (const bool left : {true, false}) {
      if (both && !left) continue;
      std::vector<std::string> cells = {row.parameter, gait_display_unit(row.unit),
                                        both ? "both" : (left ? "left" : "right")};
      for (std::size_t k = 0; k < n; ++k) cells.push_back(value_text(row, k, left));
      for (std::size_t k = 1; k < n; ++k) cells.push_back(diff_text(row, k, left));
      cells.push_back(band_text(row));
      t.rows.push_back(std::move(cells));
    }
  }
  return t;
}

std::string format_compare(const CompareResult& r) {
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "subject %s, rig %s%s\n", quoted_or_none(r.subject).c_str(),
                r.rig_id.empty() ? "" : ("\"" + r.rig_id + "\" ").c_str(),
                r.rig_fingerprint.c_str());
  out += buf;
  for (std::size_t k = 0; k < r.visits.size(); ++k) {
    const CompareVisit& v = r.visits[k];
    std::snprintf(buf, sizeof buf, "visit %zu: %s, %s%s, %zu + %zu strides\n", k + 1,
                  v.session_path.c_str(), v.start_time_utc.c_str(),
                  v.task.empty() ? "" : (", task \"" + v.task + "\"").c_str(),
                  v.gait.report.leg(Leg::kLeft).strides.size(),
                  v.gait.report.leg(Leg::kRight).strides.size());
    out += buf;
  }
  out += "\n";
  const CompareTable& t = r.table;
  std::vector<std::size_t> width(t.header.size(), 0);
  for (std::size_t c = 0; c < t.header.size(); ++c) width[c] = t.header[c].size();
  for (const auto& row : t.rows)
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  const auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(width[c] - cells[c].size(), ' ');
      s += c < 3 ? cells[c] + pad : pad + cells[c];
      s += c + 1 < cells.size() ? "  " : "\n";
    }
    return s;
  };
  out += line(t.header);
  for (const auto& row : t.rows) out += line(row);
  out += "\nband \"" + r.band.band.name + "\": " + r.band.band.title +
         " (mean +- 1 SD; values outside are marked below or above band)\n";
  std::set<std::string> cited;
  for (const gait::ParameterBand& p : r.band.band.parameters)
    if (cited.insert(p.source.citation).second) out += "  " + p.source.citation + "\n";
  for (const gait::CurveBand& c : r.band.band.curves)
    if (cited.insert(c.source.citation).second) out += "  " + c.source.citation + "\n";
  bool any_mdc = false;
  for (const CompareRow& row : r.rows)
    if (row.mdc) {
      if (!any_mdc) out += "minimal detectable changes:\n";
      any_mdc = true;
      out += "  " + row.parameter + ": " + gait_display_number(row.mdc->value, row.unit) + " " +
             gait_display_unit(row.unit) + " (" + row.mdc->source.citation + ")\n";
    }
  if (!any_mdc)
    out += "no MDC: the band states no minimal detectable change for these parameters, so no "
           "difference is called real\n";
  out += "curves: the knee pairs' distances over the stride (0-100 %), one per visit and leg\n";
  for (const std::string& w : r.warnings) out += "warning: " + w + "\n";
  return out;
}

std::string compare_json(const CompareResult& r) {
  using nlohmann::json;
  json visits = json::array();
  for (const CompareVisit& v : r.visits)
    visits.push_back({{"session", v.session_path},
                      {"start_time_utc", v.start_time_utc},
                      {"task", v.task},
                      {"source", v.source},
                      {"distances", v.gait.distances},
                      {"strides_left", v.gait.report.leg(Leg::kLeft).strides.size()},
                      {"strides_right", v.gait.report.leg(Leg::kRight).strides.size()}});
  const auto numbers = [](const std::vector<double>& v) {
    json a = json::array();
    for (const double x : v) a.push_back(number_or_null(x));
    return a;
  };
  const auto marks = [](const std::vector<gait::BandMark>& v) {
    json a = json::array();
    for (const gait::BandMark m : v) a.push_back(gait::to_string(m));
    return a;
  };
  json rows = json::array();
  for (const CompareRow& row : r.rows) {
    json j = {{"parameter", row.parameter},
              {"unit", row.unit},
              {"left", numbers(row.left)},
              {"right", numbers(row.right)},
              {"diff_left", numbers(row.diff_left)},
              {"diff_right", numbers(row.diff_right)},
              {"left_band", marks(row.left_mark)},
              {"right_band", marks(row.right_mark)}};
    if (row.mdc) {
      j["mdc"] = {{"value", row.mdc->value}, {"source", source_json(row.mdc->source)}};
      j["exceeds_mdc_left"] = row.exceeds_left;
      j["exceeds_mdc_right"] = row.exceeds_right;
    } else {
      j["mdc"] = nullptr;
    }
    if (row.band)
      j["band"] = {{"mean", row.band->mean}, {"sd", row.band->sd}, {"low", row.band->low()},
                   {"high", row.band->high()}, {"source", source_json(row.band->source)}};
    else
      j["band"] = nullptr;
    rows.push_back(j);
  }
  json curves = json::array();
  for (const CompareCurve& c : r.curves)
    curves.push_back({{"visit", c.visit + 1},
                      {"leg", c.leg},
                      {"pair", c.pair},
                      {"quantity", c.quantity},
                      {"unit", c.unit},
                      {"strides", c.strides},
                      {"mean", numbers(c.mean)},
                      {"sd", numbers(c.sd)}});
  json band_curves = json::array();
  for (const gait::CurveBand& c : r.band.band.curves)
    band_curves.push_back({{"curve", c.curve},
                           {"unit", c.unit},
                           {"mean", c.mean},
                           {"sd", c.sd},
                           {"source", source_json(c.source)}});
  const json doc = {{"format", "metrack-compare/1"},
                    {"subject", r.subject},
                    {"rig_id", r.rig_id},
                    {"rig_fingerprint", r.rig_fingerprint},
                    {"visits", visits},
                    {"difference", "visit k - visit 1"},
                    {"band_rule", "outside = below mean - 1 SD or above mean + 1 SD"},
                    {"band", {{"name", r.band.band.name}, {"title", r.band.band.title},
                              {"curves", band_curves}}},
                    {"parameters", rows},
                    {"curve_points", gait::kCurvePoints},
                    {"curves", curves},
                    {"warnings", r.warnings}};
  return doc.dump(2) + "\n";
}

}  // namespace metrack::io
