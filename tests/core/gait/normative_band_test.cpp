// Normative bands (core/gait/normative_band.h): outside-band marking against
// analytic values and curves, resampling to 101 points against a line and a
// known polygon, the gait report's parameters against a band.
#include "core/gait/normative_band.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/error.h"

namespace metrack::gait {
namespace {

TEST(NormativeBand, MarksValuesBelowInsideAndAboveMeanPlusMinusOneSd) {
  ParameterBand b{"stride time", "s", 1.10, 0.07, {}};
  EXPECT_DOUBLE_EQ(b.low(), 1.03);
  EXPECT_DOUBLE_EQ(b.high(), 1.17);
  EXPECT_EQ(mark_value(b, 1.02), BandMark::kBelow);
  EXPECT_EQ(mark_value(b, 1.03), BandMark::kInside);  // the limits belong to the band
  EXPECT_EQ(mark_value(b, 1.10), BandMark::kInside);
  EXPECT_EQ(mark_value(b, 1.17), BandMark::kInside);
  EXPECT_EQ(mark_value(b, 1.18), BandMark::kAbove);
  EXPECT_EQ(mark_value(b, NAN), BandMark::kNoValue);
  EXPECT_STREQ(to_string(BandMark::kAbove), "above");
  EXPECT_STREQ(to_string(BandMark::kNoValue), "n/a");
}

TEST(NormativeBand, MarksACurvePointByPoint) {
  // Band: 30 + 20 sin(2 pi p), SD 5. Curve: the band's mean shifted by
  // 8 sin(4 pi p): outside exactly where |8 sin(4 pi p)| > 5.
  CurveBand band{"knee flexion", "deg", {}, {}, {}};
  std::vector<double> curve;
  for (int k = 0; k < kCurvePoints; ++k) {
    const double p = k / 100.0;
    band.mean.push_back(30 + 20 * std::sin(2 * std::numbers::pi * p));
    band.sd.push_back(5.0);
    curve.push_back(band.mean.back() + 8 * std::sin(4 * std::numbers::pi * p));
  }
  const std::vector<BandMark> marks = mark_curve(band, curve);
  ASSERT_EQ(marks.size(), static_cast<std::size_t>(kCurvePoints));
  int outside = 0;
  for (int k = 0; k < kCurvePoints; ++k) {
    const double shift = 8 * std::sin(4 * std::numbers::pi * k / 100.0);
    const BandMark want = shift > 5 ? BandMark::kAbove
                                    : (shift < -5 ? BandMark::kBelow : BandMark::kInside);
    EXPECT_EQ(marks[static_cast<std::size_t>(k)], want) << k;
    outside += want != BandMark::kInside;
  }
  // |sin x| > 5/8 on 1 - 2 asin(5/8) / pi of the cycle: 57 % of the points.
  EXPECT_NEAR(outside / 101.0, 1 - 2 * std::asin(5.0 / 8.0) / std::numbers::pi, 0.03);
  EXPECT_THROW(mark_curve(band, std::vector<double>(51, 0.0)), Error);
}

TEST(NormativeBand, ResamplesToOnePointPerPercent) {
  // A line through 51 points at every 2 % comes back exact at all 101.
  std::vector<double> p, v;
  for (int k = 0; k <= 50; ++k) p.push_back(2.0 * k), v.push_back(3.0 + 0.5 * (2.0 * k));
  const std::vector<double> out = resample_to_curve_points(p, v);
  ASSERT_EQ(out.size(), 101u);
  for (int k = 0; k <= 100; ++k) EXPECT_NEAR(out[static_cast<std::size_t>(k)], 3.0 + 0.5 * k, 1e-12);
  // A polygon: the odd points are their neighbours' mean, the even ones verbatim.
  std::vector<double> w;
  for (int k = 0; k <= 50; ++k) w.push_back(k % 3 == 0 ? 10.0 : -2.0 * k);
  const std::vector<double> o = resample_to_curve_points(p, w);
  for (int k = 0; k <= 50; ++k) EXPECT_DOUBLE_EQ(o[static_cast<std::size_t>(2 * k)], w[static_cast<std::size_t>(k)]);
  for (int k = 0; k < 50; ++k)
    EXPECT_DOUBLE_EQ(o[static_cast<std::size_t>(2 * k + 1)], 0.5 * (w[static_cast<std::size_t>(k)] + w[static_cast<std::size_t>(k + 1)]));
}

TEST(NormativeBand, RefusesAGridThatIsNotZeroToHundredAscending) {
  EXPECT_THROW(resample_to_curve_points({0, 50, 99}, {1, 2, 3}), Error);
  EXPECT_THROW(resample_to_curve_points({1, 50, 100}, {1, 2, 3}), Error);
  EXPECT_THROW(resample_to_curve_points({0, 60, 50, 100}, {1, 2, 3, 4}), Error);
  EXPECT_THROW(resample_to_curve_points({0, 100}, {1, 2, 3}), Error);
}

TEST(NormativeBand, MarksTheGaitReportsParametersThatHaveABand) {
  GaitReport report;
  report.symmetry = {{"stride time", "s", 1.00, 1.12, 0.0},
                     {"cadence", "steps/min", 120.0, 107.1, 0.0},
                     {"knee-pair range of motion", "m", 0.025, 0.026, 0.0}};
  NormativeBand band;
  band.parameters = {{"stride time", "s", 1.10, 0.07, {}},
                     {"cadence", "steps/min", 109.5, 7.0, {}}};
  const std::vector<ParameterMark> m = mark_parameters(report, band);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].left_mark, BandMark::kBelow);   // 1.00 < 1.03
  EXPECT_EQ(m[0].right_mark, BandMark::kInside);  // 1.12
  EXPECT_EQ(m[1].left_mark, BandMark::kAbove);   // 120 > 116.5
  EXPECT_EQ(m[1].right_mark, BandMark::kInside);
  EXPECT_EQ(m[2].band, nullptr);  // a distance has no published band
  EXPECT_EQ(m[2].left_mark, BandMark::kNoValue);
  // A unit that differs is no match.
  EXPECT_EQ(band.parameter("stride time", "ms"), nullptr);
}

}  // namespace
}  // namespace metrack::gait
