#pragma once
// Distance error metrics of the paper (section 3.3, Table 1; Figure 4;
// docs/dev/architecture.md#calibration): per pair the MAE, RMSE, mean and standard deviation of the
// error e = estimate - truth (positive = the estimate is too long); over pairs the mean MAE (the
// mean of the per-pair MAEs, as in the paper) and the max MAE (the worst pair).
//
// A sample counts when both values are finite and truth <= max_distance_m (default
// 0.6 m, the paper's range). NaN marks a missing estimate or reference and is skipped.
// A pair without any counted sample has count 0 and NaN statistics, and is left out of
// the mean and max MAE (its count tells the caller).
//
// The standard deviation is the population one (divide by n), so that
// rmse^2 = mean_error^2 + std_error^2 holds exactly: the bias/spread split of Figure 4.
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace metrack::calibration {

inline constexpr double kDefaultMaxDistance_m = 0.6;  // paper section 3.3: Table 1's range

struct PairErrorStats {
  std::size_t count = 0;  // samples that counted
  double mae_m = std::numeric_limits<double>::quiet_NaN();
  double rmse_m = std::numeric_limits<double>::quiet_NaN();
  double mean_error_m = std::numeric_limits<double>::quiet_NaN();
  double std_error_m = std::numeric_limits<double>::quiet_NaN();
};

struct ErrorSummary {
  std::vector<PairErrorStats> pairs;                             // in the caller's order
  std::size_t valid_pairs = 0;                                   // pairs with count > 0
  double mean_mae_m = std::numeric_limits<double>::quiet_NaN();  // over valid pairs
  double max_mae_m = std::numeric_limits<double>::quiet_NaN();
  std::ptrdiff_t max_mae_pair = -1;  // index into pairs of the worst pair, -1 if none
};

// Throws metrack::Error if the two series differ in length (names both lengths).
PairErrorStats pair_error_stats(std::span<const double> estimate_m, std::span<const double> truth_m,
                                double max_distance_m = kDefaultMaxDistance_m);

// Mean and max MAE over the given pairs (e.g. all pairs of one recording, or all pairs of
// all validation recordings as in the paper's Table 1).
ErrorSummary summarize_errors(std::vector<PairErrorStats> pairs);

// Both steps for per-pair series: estimates_m[p] and truths_m[p] belong to pair p.
// Throws metrack::Error if the pair counts or a pair's lengths differ.
ErrorSummary evaluate_pairs(std::span<const std::vector<double>> estimates_m,
                            std::span<const std::vector<double>> truths_m,
                            double max_distance_m = kDefaultMaxDistance_m);

}  // namespace metrack::calibration
