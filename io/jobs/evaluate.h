#pragma once
// `metrack evaluate` (docs/user/cli.md): distances TSV against the optical reference ->
// per-pair MAE, mean MAE (mean of the per-pair MAEs, as in the paper) and max
// MAE, over samples whose true distance is at most max_distance_m.
#include <string>
#include <vector>

#include "core/calibration/metrics.h"

namespace metrack::io {

struct EvaluateOptions {
  std::string rig_path;
  std::string distances_path;
  std::string reference_path;
  double max_distance_m = 0.6;
};

struct EvaluateReport {
  std::vector<std::string> pairs;
  calibration::ErrorSummary summary;
  // Rig pairs the distances lack, a reference covering part of the
  // estimates' time span: the figures hold, but for less than asked.
  std::vector<std::string> warnings;
};

// Throws when nothing can be compared: a distances file without estimates, a
// reference that does not overlap it, no sample of any pair within range.
EvaluateReport run_evaluate(const EvaluateOptions& options);

// The table as printed by the CLI (cm, as in the paper's Table 1).
std::string format_evaluation(const EvaluateReport& report);

}  // namespace metrack::io
