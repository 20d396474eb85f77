// The text report of a calibration run (io/jobs/calibrate.h): what `metrack
// calibrate` prints.
#include "io/jobs/calibrate.h"

#include <cstdio>

namespace metrack::io {

std::string format_calibrate_report(const CalibrateReport& r) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "calibration (%s, range %.2f m): %zu pairs\n",
                r.calibration.method.c_str(), r.calibration.max_distance_m,
                r.calibration.pairs.size());
  out += line;
  std::snprintf(line, sizeof line, "%-8s %9s %6s %-18s %12s %12s\n", "pair", "samples", "iter",
                "stop", "before_cm", "after_cm");
  out += line;
  for (const auto& [name, p] : r.calibration.pairs) {
    std::snprintf(line, sizeof line, "%-8s %9zu %6d %-18s %12.3f %12.3f\n", name.c_str(),
                  p.train_samples, p.iterations, p.stop_reason.c_str(), 100 * p.train_mae_before_m,
                  100 * p.train_mae_after_m);
    out += line;
  }
  for (const auto& a : r.alignments) {
    if (a.from_lsl && a.alignment)
      std::snprintf(line, sizeof line,
                    "reference from LSL time stamps; cross-correlation check %+.1f ms (correlation %.4f): %s\n",
                    a.alignment->offset_s * 1e3, a.alignment->correlation, a.recording.c_str());
    else if (a.from_lsl)
      std::snprintf(line, sizeof line, "reference from LSL time stamps; no cross-correlation check (%s): %s\n",
                    a.check_error.c_str(), a.recording.c_str());
    else if (a.alignment)
      std::snprintf(line, sizeof line,
                    "reference offset %+.4f s (auto: correlation %.4f, next best %.4f): %s\n",
                    a.offset_s, a.alignment->correlation, a.alignment->next_best_correlation,
                    a.recording.c_str());
    else
      std::snprintf(line, sizeof line, "reference offset %+.4f s (given): %s\n", a.offset_s,
                    a.recording.c_str());
    out += line;
  }
  auto table = [&](const char* title, const std::vector<PairEvaluation>& evals) {
    if (evals.empty()) return;
    out += std::string(title) + "\n";
    std::snprintf(line, sizeof line, "%-28s %-8s %9s %12s %12s\n", "recording", "pair", "samples",
                  "MAE_before", "MAE_after");
    out += line;
    for (const auto& e : evals) {
      std::string rec =
          e.recording.size() > 28 ? "…" + e.recording.substr(e.recording.size() - 26) : e.recording;
      std::snprintf(line, sizeof line, "%-28s %-8s %9zu %10.3fcm %10.3fcm\n", rec.c_str(),
                    e.pair.c_str(), e.before.count, 100 * e.before.mae_m, 100 * e.after.mae_m);
      out += line;
    }
    const MaeSummary b = summarize(evals, false), a = summarize(evals, true);
    std::snprintf(line, sizeof line, "mean MAE %.3f cm -> %.3f cm, max MAE %.3f cm -> %.3f cm\n",
                  100 * b.mean_m, 100 * a.mean_m, 100 * b.max_m, 100 * a.max_m);
    out += line;
  };
  table("training recordings:", r.training);
  table("validation recordings:", r.validation);
  for (const auto& w : r.warnings) out += "warning: " + w + "\n";
  if (r.cancelled) out += "interrupted: the weights are the best found so far\n";
  return out;
}

}  // namespace metrack::io
