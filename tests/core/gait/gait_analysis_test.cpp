// Gait parameters on analytic signals whose period, phase and range are known
// in closed form (issue 12): the truth comes from the signal's definition,
// never from the analysis' own output.
#include "core/gait/gait_analysis.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/units.h"

namespace metrack::gait {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kFrameS = 512.0 / 48000.0;  // the rig's frame interval (93.75 Hz)

// Periodic bump centred at phase c, width w (as a knee-flexion peak).
double bump(double phase, double c, double w) {
  double d = phase - c;
  d -= std::round(d);
  return std::exp(-(d * d) / (w * w));
}

// A knee-pair distance: a deep swing dip at phase `dip_phase` and a shallow
// stance dip 0.41 cycle later, as thigh-shank distances look. Its minimum is
// at the swing dip's centre (the stance bump's tail there is < 1e-15).
struct KneeSignal {
  double period_s = 1.1;
  double phase0 = 0.0;  // phase at t = 0
  double dip_phase = 0.72;
  double base_m = 0.32;
  double swing_m = 0.045;
  double stance_m = 0.01;
  double at(double t) const {
    const double ph = t / period_s + phase0;
    return base_m - swing_m * bump(ph, dip_phase, 0.12) -
           stance_m * bump(ph, dip_phase + 0.41, 0.07);
  }
  // Time of the k-th dip after t = 0 (k = 0, 1, ...): the analytic events.
  double dip_time(int k) const {
    double first = (dip_phase - phase0) * period_s;
    while (first < 0) first += period_s;
    return first + k * period_s;
  }
  // Range of one stride, on a fine grid over one period.
  double range_m() const {
    double lo = 1e9, hi = -1e9;
    for (int i = 0; i < 100000; ++i) {
      const double v = at(period_s * i / 100000.0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    return hi - lo;
  }
};

std::vector<double> frame_times(double duration_s, double t0 = 0.5 * kFrameS) {
  std::vector<double> t;
  for (double x = t0; x < duration_s; x += kFrameS) t.push_back(x);
  return t;
}

std::vector<double> sample(const KneeSignal& s, const std::vector<double>& t) {
  std::vector<double> x;
  for (double ti : t) x.push_back(s.at(ti));
  return x;
}

GaitInput two_legs(const std::vector<double>& t, const KneeSignal& left, const KneeSignal& right) {
  GaitInput in;
  in.time_s = t;
  in.pairs = {{"A1-S0", sample(left, t)}, {"A0-S1", sample(right, t)}};
  in.knee_pair = {0, 1};
  return in;
}

TEST(StrideEvents, PeriodIsTheStrideNotAMultipleOrAHalf) {
  const std::vector<double> t = frame_times(40.0);
  for (double period : {0.7, 1.1, 1.6, 2.4}) {
    KneeSignal s;
    s.period_s = period;
    const StrideEvents ev = detect_stride_events(t, sample(s, t));
    EXPECT_NEAR(ev.period_s, period, 0.002 * period) << period;
  }
  // A pure sine has no preferred multiple either.
  std::vector<double> x;
  for (double ti : t) x.push_back(std::sin(kTwoPi * ti / 0.95));
  EXPECT_NEAR(estimate_period(x, kFrameS).period_s, 0.95, 0.002);
}

TEST(StrideEvents, OneEventPerStrideAtTheSwingDip) {
  KneeSignal s;
  s.phase0 = 0.3;
  const std::vector<double> t = frame_times(60.0);
  const StrideEvents ev = detect_stride_events(t, sample(s, t));
  const int expected =
      static_cast<int>((60.0 - 0.15 * s.period_s - s.dip_time(0)) / s.period_s) + 1;
  ASSERT_EQ(static_cast<int>(ev.time_s.size()), expected);
  // The smoothing is symmetric and the dip is too: no lag, and the parabola
  // places it within a small part of a frame.
  for (std::size_t k = 0; k < ev.time_s.size(); ++k)
    EXPECT_NEAR(ev.time_s[k], s.dip_time(static_cast<int>(k)), 0.1 * kFrameS) << k;
}

TEST(GaitAnalysis, StrideTimeCadenceRangeAndCurvesOfAKnownSignal) {
  KneeSignal s;
  s.phase0 = 0.1;
  KneeSignal r = s;
  r.phase0 = s.phase0 + 0.5;  // right leg half a stride later: symmetric gait
  const std::vector<double> t = frame_times(60.0);
  const GaitReport rep = analyze_gait(two_legs(t, s, r));
  EXPECT_TRUE(rep.warnings.empty());
  for (const LegReport& leg : rep.legs) {
    SCOPED_TRACE(to_string(leg.leg));
    EXPECT_GE(leg.strides.size(), 50u);
    EXPECT_EQ(leg.strides_cut, 2);  // before the first and after the last dip
    EXPECT_EQ(leg.strides_gap, 0);
    EXPECT_NEAR(leg.stride_time_s.mean, s.period_s, 1e-4);
    EXPECT_LT(leg.stride_time_s.cv_percent, 0.1);
    EXPECT_NEAR(leg.cadence_steps_per_min, 120.0 / s.period_s, 0.01);
    const PairStrides& knee = leg.knee();
    EXPECT_EQ(knee.range.count, static_cast<int>(leg.strides.size()));
    // Sampled at 93.75 Hz, the frames miss the extremes by far less than 1 mm.
    EXPECT_NEAR(knee.range.mean, s.range_m(), 0.001);
    EXPECT_NEAR(knee.min.mean, s.base_m - s.swing_m, 0.001);
    EXPECT_NEAR(knee.max.mean, s.base_m, 0.001);
    // The mean curve is the signal from one dip to the next.
    ASSERT_EQ(knee.curve_mean_m.size(), static_cast<std::size_t>(kCurvePoints));
    const KneeSignal& sig = leg.leg == Leg::kLeft ? s : r;
    for (int k = 0; k < kCurvePoints; ++k) {
      const double tk = sig.dip_time(0) + s.period_s * k / 100.0;
      EXPECT_NEAR(knee.curve_mean_m[k], sig.at(tk), 0.001) << k;
      EXPECT_LT(knee.curve_sd_m[k], 0.0002) << k;
    }
  }
  EXPECT_NEAR(rep.cadence_steps_per_min, 120.0 / s.period_s, 0.01);
  EXPECT_NEAR(rep.step_time_left_to_right_s.mean, 0.5 * s.period_s, 0.002);
  EXPECT_NEAR(rep.step_time_right_to_left_s.mean, 0.5 * s.period_s, 0.002);
  for (const Symmetry& si : rep.symmetry) {
    if (si.parameter != "stride time CV") {
      EXPECT_NEAR(si.si_percent, 0.0, 0.5) << si.parameter;
    }
  }
}

// A frame time of +inf at the end crashed the analysis (SIGSEGV in `gait`
// and the gait exports): non-finite times are refused by name.
TEST(GaitAnalysis, NonFiniteFrameTimesAreRefused) {
  KneeSignal s;
  KneeSignal r = s;
  r.phase0 = 0.5;
  for (const double bad : {std::numeric_limits<double>::infinity(), kNaN}) {
    std::vector<double> t = frame_times(20.0);
    GaitInput in = two_legs(t, s, r);
    in.time_s.back() = bad;
    try {
      (void)analyze_gait(in);
      ADD_FAILURE() << "accepted a frame time of " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("frame time " + std::to_string(t.size() - 1)),
                std::string::npos)
          << e.what();
    }
  }
}

// A distance that is no measurement (negative, zero, infinite) is a gap, as
// NaN is: the ranges come from the signal alone ("knee-pair distance min
// -27.51 cm" before).
TEST(GaitAnalysis, DistancesThatAreNoMeasurementAreGaps) {
  KneeSignal s;
  KneeSignal r = s;
  r.phase0 = 0.5;
  const std::vector<double> t = frame_times(60.0);
  GaitInput in = two_legs(t, s, r);
  for (std::size_t i = 100; i < in.time_s.size(); i += 97) {
    in.pairs[0].distance_m[i] = -0.2751;
    in.pairs[1].distance_m[i + 1] = std::numeric_limits<double>::infinity();
    in.pairs[0].distance_m[i + 2] = 0.0;
  }
  const GaitReport rep = analyze_gait(in);
  for (const LegReport& leg : rep.legs) {
    SCOPED_TRACE(to_string(leg.leg));
    EXPECT_NEAR(leg.knee().min.mean, s.base_m - s.swing_m, 0.001);
    EXPECT_NEAR(leg.knee().max.mean, s.base_m, 0.001);
  }
}

TEST(GaitAnalysis, AsymmetricLegsGiveTheSignOfTheSymmetryIndex) {
  KneeSignal left;
  KneeSignal right = left;
  right.swing_m = 0.06;  // the right knee flexes more
  right.phase0 = -0.4;   // right dip 0.4 stride after the left one
  const GaitReport rep = analyze_gait(two_legs(frame_times(60.0), left, right));
  // Right step (left dip -> right dip) 0.4 T, left step 0.6 T.
  EXPECT_NEAR(rep.step_time_left_to_right_s.mean, 0.4 * left.period_s, 0.002);
  EXPECT_NEAR(rep.step_time_right_to_left_s.mean, 0.6 * left.period_s, 0.002);
  const auto si = [&](const std::string& name) {
    for (const Symmetry& s : rep.symmetry)
      if (s.parameter == name) return s;
    ADD_FAILURE() << name;
    return Symmetry{};
  };
  EXPECT_NEAR(si("step time").si_percent, 100.0 * (0.4 - 0.6) / 0.5, 0.5);
  const double l = left.range_m(), r = right.range_m();
  EXPECT_NEAR(si("knee-pair range of motion").si_percent, 100.0 * (r - l) / (0.5 * (r + l)), 2.0);
  EXPECT_GT(si("knee-pair range of motion").si_percent, 20.0);
  EXPECT_NEAR(si("stride time").si_percent, 0.0, 0.1);
}

TEST(GaitAnalysis, NoiseAndIsolatedNaFramesChangeLittle) {
  KneeSignal s;
  KneeSignal r = s;
  r.phase0 = 0.5;
  const std::vector<double> t = frame_times(60.0);
  GaitInput in = two_legs(t, s, r);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.001);  // 1 mm
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (GaitSeries& p : in.pairs)
    for (double& v : p.distance_m) v = u(rng) < 0.05 ? kNaN : v + noise(rng);
  const GaitReport rep = analyze_gait(in);
  GaitOptions smooth;
  smooth.rom_smoothing_s = 0.05;
  const GaitReport rep_smooth = analyze_gait(in, smooth);
  for (Leg l : kLegs) {
    const LegReport& leg = rep.leg(l);
    EXPECT_EQ(leg.strides_gap, 0);
    EXPECT_GE(leg.strides.size(), 52u);
    EXPECT_NEAR(leg.stride_time_s.mean, s.period_s, 0.001 * s.period_s);
    // Raw frames: the noise's extremes widen every range (1 mm SD over ~100
    // frames: about +2.5 mm); a 50 ms average removes most of that.
    EXPECT_GT(leg.knee().range.mean, s.range_m());
    EXPECT_LT(leg.knee().range.mean, s.range_m() + 0.004);
    EXPECT_NEAR(rep_smooth.leg(l).knee().range.mean, s.range_m(), 0.0015);
    EXPECT_EQ(leg.knee().strides_with_gaps, 0);  // isolated n/a frames are bridged
  }
}

TEST(GaitAnalysis, GapsAreLeftOutAndCounted) {
  KneeSignal s;
  KneeSignal r = s;
  r.phase0 = 0.5;
  const std::vector<double> t = frame_times(60.0);
  GaitInput in = two_legs(t, s, r);
  const GaitReport clean = analyze_gait(in);
  // A 0.4 s gap around the left leg's 20th dip, and a 0.3 s gap in the right
  // leg's 10th stride away from its dips.
  const double gap_l = s.dip_time(20), gap_r = r.dip_time(10) + 0.5 * s.period_s;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (std::abs(t[i] - gap_l) < 0.2) in.pairs[0].distance_m[i] = kNaN;
    if (std::abs(t[i] - gap_r) < 0.15) in.pairs[1].distance_m[i] = kNaN;
  }
  const GaitReport rep = analyze_gait(in);
  const LegReport& left = rep.leg(Leg::kLeft);
  const LegReport& right = rep.leg(Leg::kRight);
  // Left: the dip is lost, so the two strides around it become one interval
  // of two periods, left out.
  EXPECT_EQ(left.strides_gap, 1);
  EXPECT_EQ(left.strides.size() + 2, clean.leg(Leg::kLeft).strides.size());
  EXPECT_NEAR(left.stride_time_s.mean, s.period_s, 1e-4);
  for (const Stride& st : left.strides) EXPECT_FALSE(st.start_s < gap_l && gap_l < st.end_s);
  // Right: both dips are seen, the stride time counts, but its range and
  // curve are left out for that pair.
  EXPECT_EQ(right.strides_gap, 0);
  EXPECT_EQ(right.strides.size(), clean.leg(Leg::kRight).strides.size());
  EXPECT_EQ(right.knee().strides_with_gaps, 1);
  EXPECT_EQ(right.knee().range.count + 1, static_cast<int>(right.strides.size()));
  EXPECT_NEAR(right.knee().range.mean, s.range_m(), 0.001);
  // The right leg's strides seen by the left pair: the gap's strides lack it.
  EXPECT_GE(right.pairs[0].strides_with_gaps, 1);
}

TEST(GaitAnalysis, StridesCutByTheRecordingAreLeftOutAndCounted) {
  KneeSignal s;
  s.phase0 = 0.0;
  KneeSignal r = s;
  r.phase0 = 0.5;
  // From mid-stride to mid-stride: the partial strides at both ends are left out.
  std::vector<double> t;
  const double start = s.dip_time(0) + 0.3 * s.period_s, end = s.dip_time(30) + 0.4 * s.period_s;
  for (double x = start; x < end; x += kFrameS) t.push_back(x);
  const GaitReport rep = analyze_gait(two_legs(t, s, r));
  const LegReport& left = rep.leg(Leg::kLeft);
  EXPECT_EQ(left.strides_cut, 2);
  EXPECT_EQ(left.event_times_s.size(), 30u);  // dips 1..30
  EXPECT_EQ(left.strides.size(), 29u);
  EXPECT_NEAR(left.strides.front().start_s, s.dip_time(1), 0.1 * kFrameS);
  EXPECT_NEAR(left.strides.back().end_s, s.dip_time(30), 0.1 * kFrameS);
  EXPECT_NEAR(left.knee().range.mean, s.range_m(), 0.001);
}

TEST(GaitAnalysis, PerMinuteTrendsFollowAChangeOfCadence) {
  // Minute 1 at 1.0 s per stride, minute 2 at 1.25 s (phase-continuous).
  std::vector<double> t = frame_times(120.0);
  const auto phase = [](double x) { return x < 60.0 ? x / 1.0 : 60.0 + (x - 60.0) / 1.25; };
  GaitInput in;
  in.time_s = t;
  in.pairs = {{"L", {}}, {"R", {}}};
  in.knee_pair = {0, 1};
  for (double x : t) {
    in.pairs[0].distance_m.push_back(0.3 - 0.04 * bump(phase(x), 0.72, 0.12));
    in.pairs[1].distance_m.push_back(0.3 - 0.04 * bump(phase(x) + 0.5, 0.72, 0.12));
  }
  const GaitReport rep = analyze_gait(in);
  ASSERT_EQ(rep.trends.size(), 2u);
  for (int leg = 0; leg < 2; ++leg) {
    EXPECT_NEAR(rep.trends[0].stride_time_s[leg], 1.0, 0.01);
    EXPECT_NEAR(rep.trends[1].stride_time_s[leg], 1.25, 0.0125);
    EXPECT_NEAR(rep.trends[0].cadence_steps_per_min[leg], 120.0, 1.2);
    EXPECT_NEAR(rep.trends[1].cadence_steps_per_min[leg], 96.0, 0.96);
    EXPECT_GE(rep.trends[0].strides[leg] + rep.trends[1].strides[leg], 104);
  }
}

TEST(GaitAnalysis, StandingStillHasNoStrides) {
  const std::vector<double> t = frame_times(30.0);
  GaitInput in;
  in.time_s = t;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.0005);
  in.pairs = {{"L", {}}, {"R", {}}};
  for (GaitSeries& p : in.pairs)
    for (std::size_t i = 0; i < t.size(); ++i) p.distance_m.push_back(0.32 + noise(rng));
  in.knee_pair = {0, 1};
  const GaitReport rep = analyze_gait(in);
  EXPECT_TRUE(rep.leg(Leg::kLeft).strides.empty());
  EXPECT_TRUE(rep.leg(Leg::kRight).strides.empty());
  EXPECT_EQ(rep.warnings.size(), 2u);
  EXPECT_TRUE(std::isnan(rep.cadence_steps_per_min));
}

TEST(GaitAnalysis, RefusesInputsThatCannotBeAnalysed) {
  GaitInput in;
  in.time_s = {0.0, 0.01, 0.02};
  in.pairs = {{"L", {0.3, 0.3}}, {"R", {0.3, 0.3, 0.3}}};
  in.knee_pair = {0, 1};
  EXPECT_THROW(analyze_gait(in), Error);
  in.pairs[0].distance_m.push_back(0.3);
  in.knee_pair = {0, 0};
  EXPECT_THROW(analyze_gait(in), Error);
  in.knee_pair = {0, 2};
  EXPECT_THROW(analyze_gait(in), Error);
}

TEST(GaitStats, MeanSdCvAndSymmetryIndex) {
  const Stats s = stats_of({1.0, 2.0, 3.0});
  EXPECT_EQ(s.count, 3);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.sd, 1.0);
  EXPECT_DOUBLE_EQ(s.cv_percent, 50.0);
  EXPECT_TRUE(std::isnan(stats_of({}).mean));
  EXPECT_TRUE(std::isnan(stats_of({1.0}).sd));
  EXPECT_DOUBLE_EQ(symmetry_index_percent(1.0, 3.0), 100.0);  // right larger: positive
  EXPECT_DOUBLE_EQ(symmetry_index_percent(3.0, 1.0), -100.0);
}

TEST(GaitCurves, NormalizedStrideIsLinearInterpolationAt101Points) {
  std::vector<double> t, x;
  for (int i = 0; i < 200; ++i) t.push_back(0.01 * i), x.push_back(2.0 * 0.01 * i);
  const std::vector<double> c = normalized_stride(t, x, {0.105, 1.105});
  ASSERT_EQ(c.size(), 101u);
  for (int k = 0; k <= 100; ++k) EXPECT_NEAR(c[k], 2.0 * (0.105 + k / 100.0), 1e-12);
  x[50] = kNaN;
  EXPECT_TRUE(normalized_stride(t, x, {0.105, 1.105}).empty());
  EXPECT_TRUE(normalized_stride(t, x, {1.2, 2.5}).empty());  // past the end
}

}  // namespace
}  // namespace metrack::gait
