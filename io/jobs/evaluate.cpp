#include "io/jobs/evaluate.h"

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/reference.h"
#include "io/distances_tsv.h"
#include "io/reference_tsv.h"
#include "io/rig_json.h"

namespace metrack::io {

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
  if (!table.time_s.empty() &&
      (table.time_s.back() < track.time_s.front() || table.time_s.front() > track.time_s.back()))
    throw Error(o.reference_path + ": covers " + std::to_string(track.time_s.front()) + " to " +
                std::to_string(track.time_s.back()) + " s, which does not overlap " +
                o.distances_path);

  EvaluateReport report;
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
      std::snprintf(line, sizeof line, "%-8s %9zu %9.3f %9.3f %9.3f %9.3f\n", r.pairs[p].c_str(),
                    s.count, 100 * s.mae_m, 100 * s.rmse_m, 100 * s.mean_error_m,
                    100 * s.std_error_m);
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
