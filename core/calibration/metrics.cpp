#include "core/calibration/metrics.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace metrack::calibration {

PairErrorStats pair_error_stats(std::span<const double> estimate_m, std::span<const double> truth_m,
                                double max_distance_m) {
  if (estimate_m.size() != truth_m.size()) {
    throw Error("error metrics: " + std::to_string(estimate_m.size()) + " estimates but " +
                std::to_string(truth_m.size()) + " reference distances");
  }
  const auto counts = [&](std::size_t i) {
    return std::isfinite(estimate_m[i]) && std::isfinite(truth_m[i]) &&
           truth_m[i] <= max_distance_m;
  };
  // Two passes (mean, then spread) rather than sums of squares: the spread of
  // millimetre errors must not drown in the round-off of their squares.
  PairErrorStats stats;
  double sum = 0.0;
  double sum_abs = 0.0;
  for (std::size_t i = 0; i < estimate_m.size(); ++i) {
    if (!counts(i)) continue;
    const double e = estimate_m[i] - truth_m[i];
    ++stats.count;
    sum += e;
    sum_abs += std::abs(e);
  }
  if (stats.count == 0) return stats;
  const double n = static_cast<double>(stats.count);
  const double mean = sum / n;
  double sum_dev_sq = 0.0;
  for (std::size_t i = 0; i < estimate_m.size(); ++i) {
    if (!counts(i)) continue;
    const double dev = (estimate_m[i] - truth_m[i]) - mean;
    sum_dev_sq += dev * dev;
  }
  const double variance = sum_dev_sq / n;
  stats.mae_m = sum_abs / n;
  stats.mean_error_m = mean;
  stats.std_error_m = std::sqrt(variance);
  stats.rmse_m = std::sqrt(mean * mean + variance);
  return stats;
}

ErrorSummary summarize_errors(std::vector<PairErrorStats> pairs) {
  ErrorSummary summary;
  summary.pairs = std::move(pairs);
  double sum_mae = 0.0;
  for (std::size_t p = 0; p < summary.pairs.size(); ++p) {
    const PairErrorStats& s = summary.pairs[p];
    if (s.count == 0) continue;
    ++summary.valid_pairs;
    sum_mae += s.mae_m;
    if (summary.max_mae_pair < 0 || s.mae_m > summary.max_mae_m) {
      summary.max_mae_m = s.mae_m;
      summary.max_mae_pair = static_cast<std::ptrdiff_t>(p);
    }
  }
  if (summary.valid_pairs > 0)
    summary.mean_mae_m = sum_mae / static_cast<double>(summary.valid_pairs);
  return summary;
}

ErrorSummary evaluate_pairs(std::span<const std::vector<double>> estimates_m,
                            std::span<const std::vector<double>> truths_m, double max_distance_m) {
  if (estimates_m.size() != truths_m.size()) {
    throw Error("error metrics: estimates for " + std::to_string(estimates_m.size()) +
                " pairs but reference distances for " + std::to_string(truths_m.size()));
  }
  std::vector<PairErrorStats> pairs;
  pairs.reserve(estimates_m.size());
  for (std::size_t p = 0; p < estimates_m.size(); ++p) {
    try {
      pairs.push_back(pair_error_stats(estimates_m[p], truths_m[p], max_distance_m));
    } catch (const Error& e) {
      throw Error("pair " + std::to_string(p) + ": " + e.what());
    }
  }
  return summarize_errors(std::move(pairs));
}

}  // namespace metrack::calibration
