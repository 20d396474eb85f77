// The Review workspace's range statistics (core/review/range_statistics.h)
// against series made by hand, whose counts, MAE, bias, RMSE and largest
// error are worked out from their definitions.
#include "core/review/range_statistics.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"

namespace metrack::review {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(RangeStatistics, FramesInRangeIncludeBothEnds) {
  const std::vector<double> t = {0.0, 0.25, 0.5, 0.75, 1.0};
  FrameSpan s = frames_in_range(t, 0.25, 0.75);
  EXPECT_EQ(s.first, 1u);
  EXPECT_EQ(s.last, 4u);
  EXPECT_EQ(s.size(), 3u);
  s = frames_in_range(t, 0.3, 0.3);  // between two frames: none
  EXPECT_EQ(s.size(), 0u);
  s = frames_in_range(t, 0.5, 0.5);  // on a frame: that one
  EXPECT_EQ(s.first, 2u);
  EXPECT_EQ(s.size(), 1u);
  s = frames_in_range(t, -1.0, 5.0);
  EXPECT_EQ(s.first, 0u);
  EXPECT_EQ(s.size(), t.size());
  EXPECT_EQ(frames_in_range({}, 0.0, 1.0).size(), 0u);
}

// Six frames: three count (both finite, truth <= 0.6 m) with errors -2, +3
// and 0 cm; one estimate is NaN, one truth is beyond the range, one is NaN.
TEST(RangeStatistics, ErrorsOfAHandMadeSeries) {
  const std::vector<double> d = {0.10, 0.20, kNaN, 0.40, 0.50, 0.30};
  const std::vector<double> ref = {0.12, 0.17, 0.30, 0.40, 0.70, kNaN};
  const std::vector<std::uint8_t> reason = {0, 0, 2, 0, 7, 9};
  const PairRangeStatistics s = pair_range_statistics(d, reason, ref);
  EXPECT_EQ(s.frames, 6);
  EXPECT_EQ(s.valid_frames, 3);
  ASSERT_EQ(s.frames_by_reason.size(), static_cast<std::size_t>(kRangeReasonCodes) + 1);
  EXPECT_EQ(s.frames_by_reason, (std::vector<std::int64_t>{3, 0, 1, 0, 0, 0, 2}));
  EXPECT_EQ(s.error.count, 3u);
  EXPECT_NEAR(s.error.mae_m, 0.05 / 3.0, 1e-15);
  EXPECT_NEAR(s.error.mean_error_m, 0.01 / 3.0, 1e-15);
  EXPECT_NEAR(s.error.rmse_m, std::sqrt(0.0013 / 3.0), 1e-15);
  EXPECT_NEAR(s.max_abs_error_m, 0.03, 1e-15);
}

// A reference moving as a sine, the estimate 1 cm long throughout: MAE, bias
// and RMSE 1 cm, spread 0; then alternating +-1 cm: bias 0, spread 1 cm.
TEST(RangeStatistics, ConstantAndAlternatingOffsets) {
  std::vector<double> ref, longer, alternating;
  for (int i = 0; i < 200; ++i) {
    const double r = 0.3 + 0.1 * std::sin(0.05 * i);
    ref.push_back(r);
    longer.push_back(r + 0.01);
    alternating.push_back(r + (i % 2 ? 0.01 : -0.01));
  }
  const std::vector<std::uint8_t> valid(ref.size(), 0);
  const PairRangeStatistics a = pair_range_statistics(longer, valid, ref);
  EXPECT_EQ(a.error.count, ref.size());
  EXPECT_NEAR(a.error.mae_m, 0.01, 1e-12);
  EXPECT_NEAR(a.error.mean_error_m, 0.01, 1e-12);
  EXPECT_NEAR(a.error.rmse_m, 0.01, 1e-12);
  EXPECT_NEAR(a.error.std_error_m, 0.0, 1e-9);
  EXPECT_NEAR(a.max_abs_error_m, 0.01, 1e-12);
  const PairRangeStatistics b = pair_range_statistics(alternating, valid, ref);
  EXPECT_NEAR(b.error.mae_m, 0.01, 1e-12);
  EXPECT_NEAR(b.error.mean_error_m, 0.0, 1e-12);
  EXPECT_NEAR(b.error.rmse_m, 0.01, 1e-12);
  EXPECT_NEAR(b.error.std_error_m, 0.01, 1e-12);
  EXPECT_EQ(a.valid_frames, 200);
}

TEST(RangeStatistics, WithoutAReferenceOnlyTheFramesAreCounted) {
  const std::vector<double> d = {0.1, kNaN, 0.2};
  const std::vector<std::uint8_t> reason = {0, 1, 5};
  const PairRangeStatistics s = pair_range_statistics(d, reason, {});
  EXPECT_EQ(s.frames, 3);
  EXPECT_EQ(s.valid_frames, 1);
  EXPECT_EQ(s.frames_by_reason, (std::vector<std::int64_t>{1, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(s.error.count, 0u);
  EXPECT_TRUE(std::isnan(s.error.mae_m));
  EXPECT_TRUE(std::isnan(s.max_abs_error_m));
  // A reference with no sample within range: no error figures either.
  const std::vector<double> far = {0.9, 0.9, 0.9};
  const PairRangeStatistics f = pair_range_statistics(d, reason, far);
  EXPECT_EQ(f.error.count, 0u);
  EXPECT_TRUE(std::isnan(f.max_abs_error_m));
  // An empty range.
  const PairRangeStatistics e = pair_range_statistics({}, {}, {});
  EXPECT_EQ(e.frames, 0);
  EXPECT_EQ(e.error.count, 0u);
}

TEST(RangeStatistics, SeriesOfDifferentLengthsAreRefused) {
  const std::vector<double> d = {0.1, 0.2};
  const std::vector<std::uint8_t> reason = {0};
  EXPECT_THROW(pair_range_statistics(d, reason, {}), Error);
  const std::vector<std::uint8_t> two = {0, 0};
  const std::vector<double> ref = {0.1};
  EXPECT_THROW(pair_range_statistics(d, two, ref), Error);
}

}  // namespace
}  // namespace metrack::review
