// The causal precise estimator (core/estimator/live_precise.h): its smoothing
// is the offline one's with the live taps, at a fixed delay of h frames; a
// tone comes out at the closed form's gain with no phase shift at that delay;
// and the delay is within the 60 ms a live view may take.
#include "core/estimator/live_precise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

namespace metrack::estimator {
namespace {

constexpr double kRate = 93.75;

FrameResult frame_of(const std::vector<PairRatios>& z, const std::vector<bool>& valid) {
  FrameResult r;
  r.pairs.resize(z.size());
  for (std::size_t p = 0; p < z.size(); ++p) {
    r.pairs[p].valid = valid[p];
    r.pairs[p].ratio_fit = z[p];
  }
  return r;
}

TEST(LivePrecise, DelayIsFiveFramesWithinSixtyMilliseconds) {
  const LivePrecise live(1, live_smoothing(kRate));
  EXPECT_EQ(live.delay_frames(), 5);
  EXPECT_LE(live.delay_frames() / kRate, 0.060);
  EXPECT_EQ(live.taps().size(), 11u);
  // Gait's harmonics pass: within 1 % to 3 Hz, 4 % to 5 Hz (closed form).
  for (double f = 0.0; f <= 3.0; f += 0.25)
    EXPECT_NEAR(taps_gain(live.taps(), f, kRate), 1.0, 0.01);
  EXPECT_NEAR(taps_gain(live.taps(), 5.0, kRate), 1.0, 0.04);
}

// Streaming with gaps and an end flushed by push_gap(): every frame equals
// the whole-series smoothing (smooth_series) with the same taps, which is
// tested against direct convolution and closed forms in field_smoother_test.
TEST(LivePrecise, EqualsTheWholeSeriesSmoothingWithTheSameTaps) {
  const FieldSmootherOptions o = live_smoothing(kRate);
  constexpr int kPairs = 2, kFrames = 300;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::bernoulli_distribution gap(0.08);
  std::vector<std::vector<PairRatios>> z(kPairs, std::vector<PairRatios>(kFrames));
  std::vector<std::vector<std::uint8_t>> valid(kPairs, std::vector<std::uint8_t>(kFrames));
  for (int p = 0; p < kPairs; ++p)
    for (int n = 0; n < kFrames; ++n) {
      for (auto& v : z[p][n]) v = {noise(rng), noise(rng)};
      valid[p][n] = gap(rng) ? 0 : 1;
    }
  std::vector<std::vector<PairRatios>> want(kPairs);
  for (int p = 0; p < kPairs; ++p) want[p] = smooth_series(z[p], valid[p], o);

  LivePrecise live(kPairs, o);
  int checked = 0;
  const auto check_centre = [&] {
    const std::int64_t c = live.centre();
    if (c < 0) return;
    for (int p = 0; p < kPairs; ++p) {
      PairRatios got{};
      const bool ok = live.smoothed(p, got);
      ASSERT_EQ(ok, valid[p][c] != 0) << p << " " << c;
      if (!ok) continue;
      for (std::size_t e = 0; e < got.size(); ++e)
        EXPECT_NEAR(std::abs(got[e] - want[p][c][e]), 0.0, 1e-12) << p << " " << c;
      ++checked;
    }
  };
  for (int n = 0; n < kFrames; ++n) {
    std::vector<PairRatios> zn(kPairs);
    std::vector<bool> vn(kPairs);
    for (int p = 0; p < kPairs; ++p) {
      zn[p] = z[p][n];
      vn[p] = valid[p][n] != 0;
    }
    live.push(frame_of(zn, vn));
    check_centre();
  }
  for (int k = 0; k < live.delay_frames(); ++k) {  // past the end
    live.push_gap();
    check_centre();
  }
  EXPECT_EQ(live.centre(), kFrames - 1);
  int expected = 0;
  for (int p = 0; p < kPairs; ++p)
    for (int n = 0; n < kFrames; ++n) expected += valid[p][n];
  EXPECT_EQ(checked, expected);
}

// A tone z_n = 1 + a cos(2 pi f n / rate) on every ratio: frame centre()
// comes out as 1 + a |H(f)| cos(2 pi f centre / rate), zero phase at h frames.
TEST(LivePrecise, AToneComesOutAtTheTapsGainWithNoPhaseShiftAtTheDelay) {
  for (const double f_hz : {1.0, 3.0, 5.0}) {
    LivePrecise live(1, live_smoothing(kRate));
    const double gain = taps_gain(live.taps(), f_hz, kRate);
    const double a = 0.1;
    for (int n = 0; n < 200; ++n) {
      PairRatios z;
      for (auto& v : z) v = 1.0 + a * std::cos(2.0 * std::numbers::pi * f_hz * n / kRate);
      live.push(frame_of({z}, {true}));
      const std::int64_t c = live.centre();
      if (c < live.delay_frames()) continue;  // the start renormalizes over fewer taps
      PairRatios got{};
      ASSERT_TRUE(live.smoothed(0, got));
      const double want =
          1.0 + a * gain * std::cos(2.0 * std::numbers::pi * f_hz * static_cast<double>(c) / kRate);
      EXPECT_NEAR(got[4].real(), want, 1e-12) << f_hz << " Hz, frame " << c;
      EXPECT_NEAR(got[4].imag(), 0.0, 1e-15);
    }
  }
}

}  // namespace
}  // namespace metrack::estimator
