// Error metrics against values computed by hand (paper Table 1, Figure 4).
#include "core/calibration/metrics.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"

namespace metrack::calibration {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kExact = 1e-15;  // a handful of operations on O(0.1) values

TEST(CalibrationMetrics, HandComputedPair) {
  // errors e = +0.01, -0.02, +0.03, +0.00 m
  const std::vector<double> estimate{0.21, 0.28, 0.43, 0.5};
  const std::vector<double> truth{0.20, 0.30, 0.40, 0.5};
  const PairErrorStats s = pair_error_stats(estimate, truth);
  EXPECT_EQ(s.count, 4u);
  EXPECT_NEAR(s.mae_m, 0.06 / 4, kExact);                // (1+2+3+0)/4 cm
  EXPECT_NEAR(s.mean_error_m, 0.02 / 4, kExact);         // (1-2+3+0)/4 cm
  EXPECT_NEAR(s.rmse_m, std::sqrt(0.0014 / 4), kExact);  // (1+4+9+0)/4 cm^2
  // population spread: mean 0.5 cm, deviations 0.5, -2.5, 2.5, -0.5 cm -> 13/4 cm^2
  EXPECT_NEAR(s.std_error_m, std::sqrt(13.0 / 4) * 0.01, kExact);
  EXPECT_NEAR(s.rmse_m * s.rmse_m, s.mean_error_m * s.mean_error_m + s.std_error_m * s.std_error_m,
              kExact);
}

TEST(CalibrationMetrics, NanAndFarSamplesAreExcluded) {
  const std::vector<double> estimate{0.21, kNan, 0.43, 0.75, 0.30, 0.61};
  const std::vector<double> truth{0.20, 0.30, kNan, 0.70, 0.32, 0.60};
  // kept: (0.21, 0.20), (0.30, 0.32), and (0.61, 0.60) only with max distance 0.6 exactly
  const PairErrorStats s = pair_error_stats(estimate, truth, 0.6);
  EXPECT_EQ(s.count, 3u);
  EXPECT_NEAR(s.mae_m, (0.01 + 0.02 + 0.01) / 3, kExact);
  const PairErrorStats tight = pair_error_stats(estimate, truth, 0.5);
  EXPECT_EQ(tight.count, 2u);
  EXPECT_NEAR(tight.mae_m, 0.015, kExact);
  EXPECT_NEAR(tight.mean_error_m, -0.005, kExact);
  // Default range is the paper's 0.6 m.
  EXPECT_EQ(pair_error_stats(estimate, truth).count, 3u);
}

TEST(CalibrationMetrics, PairWithoutSamplesIsReportedAndLeftOut) {
  const std::vector<std::vector<double>> estimates{{0.21, 0.32}, {kNan, kNan}, {0.45}, {}};
  const std::vector<std::vector<double>> truths{{0.20, 0.30}, {0.2, 0.3}, {0.40}, {}};
  const ErrorSummary summary = evaluate_pairs(estimates, truths);
  ASSERT_EQ(summary.pairs.size(), 4u);
  EXPECT_EQ(summary.pairs[1].count, 0u);
  EXPECT_TRUE(std::isnan(summary.pairs[1].mae_m));
  EXPECT_TRUE(std::isnan(summary.pairs[1].std_error_m));
  EXPECT_EQ(summary.pairs[3].count, 0u);
  EXPECT_EQ(summary.valid_pairs, 2u);
  // pair 0: MAE 1.5 cm; pair 2: MAE 5 cm -> mean 3.25 cm, max 5 cm at index 2
  EXPECT_NEAR(summary.pairs[0].mae_m, 0.015, kExact);
  EXPECT_NEAR(summary.mean_mae_m, 0.0325, kExact);
  EXPECT_NEAR(summary.max_mae_m, 0.05, kExact);
  EXPECT_EQ(summary.max_mae_pair, 2);
}

TEST(CalibrationMetrics, MeanMaeIsTheMeanOfPairMaesNotOfAllSamples) {
  // Pair 0 has 1 sample with error 4 cm, pair 1 has 3 samples with error 0: the paper's
  // mean MAE is (4 + 0) / 2 = 2 cm, not 4 / 4 = 1 cm.
  const std::vector<std::vector<double>> estimates{{0.34}, {0.3, 0.3, 0.3}};
  const std::vector<std::vector<double>> truths{{0.30}, {0.3, 0.3, 0.3}};
  const ErrorSummary summary = evaluate_pairs(estimates, truths);
  EXPECT_NEAR(summary.mean_mae_m, 0.02, kExact);
  EXPECT_EQ(summary.max_mae_pair, 0);
}

TEST(CalibrationMetrics, NoValidPairAtAll) {
  const ErrorSummary summary = summarize_errors({PairErrorStats{}, PairErrorStats{}});
  EXPECT_EQ(summary.valid_pairs, 0u);
  EXPECT_TRUE(std::isnan(summary.mean_mae_m));
  EXPECT_TRUE(std::isnan(summary.max_mae_m));
  EXPECT_EQ(summary.max_mae_pair, -1);
}

TEST(CalibrationMetrics, LengthMismatchIsAnErrorNamingBothLengths) {
  const std::vector<double> a{0.1, 0.2, 0.3};
  const std::vector<double> b{0.1, 0.2};
  try {
    pair_error_stats(a, b);
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("3 estimates"), std::string::npos) << m;
    EXPECT_NE(m.find("2 reference"), std::string::npos) << m;
  }
  const std::vector<std::vector<double>> one{a};
  const std::vector<std::vector<double>> two{a, a};
  EXPECT_THROW(evaluate_pairs(one, two), Error);
  const std::vector<std::vector<double>> mismatched{b};
  try {
    evaluate_pairs(one, mismatched);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pair 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace metrack::calibration
