#include "io/jobs/evaluate.h"

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/reference.h"
#include "io/distances_tsv.h"
#include "io/reference_tsv.h"
#include "io/rig_json.h"

namespace metrack::io {

namespace {
// Below this share of the estimates' time span covered by the reference, the
// figures describe a part of the recording only: say so.
constexpr double kMinReferenceCoverage = 0.9;

// A length in cm for the table: fixed point, or exponent form where fixed
// point would break the columns.
std::string cm(double m) {
  char buf[32];
  const double v = 100.0 * m;
  std::snprintf(buf, sizeof buf, std::abs(v) < 1e5 ? "%9.3f" : "%9.2e", v);
  return buf;
}
}  // namespace

EvaluateReport run_evaluate(const EvaluateOptions& o) {
  if (!(o.max_distance_m > 0.0)) throw Error("--max-distance must be positive");
  const Rig rig = read_rig_file(o.rig_path);
  const DistanceTable table = read_distances_tsv(o.distances_path);
  const ReferenceTrack track = read_reference_tsv(o.reference_path);
  const auto names = pair_names(rig);
  for (const auto& p : table.pairs)
    if (std::find(names.begin(), names.end(), p) == names.end())
      throw Error(o.distances_path + ": column " + p + " is not a pair of the rig " + o.rig_path);
  std::vector<std::string> nodes;
  for (const auto& a : rig.actuators) nodes.push_back(a.name);
  for (const auto& s : rig.sensors) nodes.push_back(s.name);
  require_reference_nodes(track, nodes, o.reference_path);
  if (table.time_s.empty())
    throw Error(o.distances_path + ": holds no estimates (a header only): nothing to evaluate");
  const double d0 = table.time_s.front(), d1 = table.time_s.back();
  const double r0 = track.time_s.front(), r1 = track.time_s.back();
  char span[200];
  std::snprintf(span, sizeof span, ": covers %.2f to %.2f s, the estimates of %s %.2f to %.2f s",
                r0, r1, o.distances_path.c_str(), d0, d1);
  if (d1 < r0 || d0 > r1) throw Error(o.reference_path + span + ": they do not overlap");

  EvaluateReport report;
  // The share of the estimates' span the reference covers.
  const double covered = d1 > d0 ? (std::min(d1, r1) - std::max(d0, r0)) / (d1 - d0) : 1.0;
  if (covered < kMinReferenceCoverage) {
    char pct[64];
    std::snprintf(pct, sizeof pct, ": only %.0f %% of them are compared", 100.0 * covered);
    report.warnings.push_back(o.reference_path + span + pct);
  }
  std::vector<std::string> missing;
  for (const auto& name : names)
    if (table.pair_index(name) < 0) missing.push_back(name);
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    report.warnings.push_back(o.distances_path + ": has no column for " + list +
                              " of the rig: the summary leaves them out");
  }
  std::vector<std::vector<double>> estimates, truths;
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t s = 0; s < rig.sensors.size(); ++s) {
      const std::string name = rig.pair_name(static_cast<int>(a), static_cast<int>(s));
      const int column = table.pair_index(name);
      if (column < 0) continue;  // a table may hold a subset of the pairs
      report.pairs.push_back(name);
      estimates.push_back(table.distance_m[column]);
      truths.push_back(reference_distances(track, track.node_index(rig.actuators[a].name),
                                           track.node_index(rig.sensors[s].name), table.time_s));
    }
  if (report.pairs.empty()) throw Error(o.distances_path + ": no pair of the rig in its columns");
  report.summary = calibration::evaluate_pairs(estimates, truths, o.max_distance_m);
  if (report.summary.valid_pairs == 0) {
    char range[32];
    std::snprintf(range, sizeof range, "%g", o.max_distance_m);
    throw Error(o.distances_path + " against " + o.reference_path +
                ": no pair has an estimate and a reference distance within " + range +
                " m at the same time: nothing to evaluate");
  }
  return report;
}

std::string format_evaluation(const EvaluateReport& r) {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line, "%-8s %9s %9s %9s %9s %9s\n", "pair", "samples", "MAE_cm",
                "RMSE_cm", "mean_cm", "std_cm");
  out += line;
  for (std::size_t p = 0; p < r.pairs.size(); ++p) {
    const auto& s = r.summary.pairs[p];
    if (s.count == 0) {
      std::snprintf(line, sizeof line, "%-8s %9zu %9s %9s %9s %9s\n", r.pairs[p].c_str(), s.count,
                    "n/a", "n/a", "n/a", "n/a");
    } else {
      std::snprintf(line, sizeof line, "%-8s %9zu %s %s %s %s\n", r.pairs[p].c_str(), s.count,
                    cm(s.mae_m).c_str(), cm(s.rmse_m).c_str(), cm(s.mean_error_m).c_str(),
                    cm(s.std_error_m).c_str());
    }
    out += line;
  }
  if (r.summary.valid_pairs == 0) {
    out += "no pair has samples within the range\n";
  } else {
    std::snprintf(line, sizeof line, "mean MAE %.3f cm, max MAE %.3f cm (%s), %zu pairs\n",
                  100 * r.summary.mean_mae_m, 100 * r.summary.max_mae_m,
                  r.pairs[r.summary.max_mae_pair].c_str(), r.summary.valid_pairs);
    out += line;
  }
  return out;
}

}  // namespace metrack::io
