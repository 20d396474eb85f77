// The Collect page's coverage figures against hand-counted inputs.
#include "core/calibration/coverage.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using metrack::calibration::CoverageLimits;
using metrack::calibration::PairCoverage;

TEST(PairCoverage, CountsWhatTrainingWouldUseAndBinsIt) {
  PairCoverage c;
  // 0.12 and 0.149 in bin 0 (10-15 cm), 0.15 in bin 1, 0.595 in bin 9; 0.05
  // is in range but below the histogram; 0.61 beyond range, NaN, an invalid
  // frame and a non-positive distance do not count.
  for (const double d : {0.12, 0.149, 0.15, 0.595, 0.05}) c.add(d, true);
  c.add(0.61, true);
  c.add(std::nan(""), true);
  c.add(0.3, false);
  c.add(-0.2, true);
  EXPECT_EQ(c.samples(), 9u);
  EXPECT_EQ(c.in_range(), 5u);
  ASSERT_EQ(c.histogram().size(), 10u);
  EXPECT_EQ(c.histogram()[0], 2u);
  EXPECT_EQ(c.histogram()[1], 1u);
  EXPECT_EQ(c.histogram()[9], 1u);
  std::size_t total = 0;
  for (const auto n : c.histogram()) total += n;
  EXPECT_EQ(total, 4u);
  EXPECT_DOUBLE_EQ(c.min_m(), 0.05);
  EXPECT_DOUBLE_EQ(c.max_m(), 0.595);
  EXPECT_NEAR(c.bin_low_m(3), 0.25, 1e-12);
}

TEST(PairCoverage, FewerThanTheWeightsIsAnErrorANarrowSpanAWarning) {
  PairCoverage c;
  EXPECT_TRUE(std::isnan(c.min_m()));
  EXPECT_EQ(c.span_m(), 0.0);
  for (int i = 0; i < 26; ++i) c.add(0.30 + 0.001 * i, true);
  EXPECT_EQ(c.verdict(), PairCoverage::Verdict::kTooFew);
  EXPECT_NE(c.message().find("26 samples"), std::string::npos) << c.message();
  c.add(0.33, true);  // the 27th: trainable, but over 3 cm only
  EXPECT_EQ(c.verdict(), PairCoverage::Verdict::kNarrow);
  EXPECT_NE(c.message().find("only 3.0 cm (30.0-33.0 cm)"), std::string::npos) << c.message();
  c.add(0.45, true);
  EXPECT_EQ(c.verdict(), PairCoverage::Verdict::kOk);
  EXPECT_EQ(c.message(), "");
  c.clear();
  EXPECT_EQ(c.in_range(), 0u);
  EXPECT_EQ(c.histogram()[4], 0u);
}

TEST(PairCoverage, TheRangeLimitFollowsTheTrainingRange) {
  CoverageLimits limits;
  limits.max_distance_m = 0.4;
  PairCoverage c(limits);
  c.add(0.45, true);
  c.add(0.35, true);
  EXPECT_EQ(c.in_range(), 1u);
}

}  // namespace
