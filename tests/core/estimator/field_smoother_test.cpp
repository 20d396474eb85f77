// The precise estimator's zero-phase smoothing (core/estimator/field_smoother.h)
// against closed forms: the taps' sum and response, a tone through the
// streaming filter (gain |H(f)|, no delay), direct convolution, a constant
// through n/a gaps and the ends (exactly the constant), every frame once.
#include "core/estimator/field_smoother.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

namespace metrack::estimator {
namespace {

constexpr double kRate = 93.75;

TEST(FieldSmoother, TapsAreALowPassWithUnitGainAtZero) {
  const FieldSmootherOptions o;  // the precise estimator's: 8 Hz, 40 taps either side, beta 6
  const auto taps = lowpass_taps(o.cutoff_hz, kRate, o.half_taps, o.kaiser_beta);
  ASSERT_EQ(taps.size(), 81u);
  double sum = 0.0;
  for (std::size_t k = 0; k < taps.size(); ++k) {
    sum += taps[k];
    EXPECT_DOUBLE_EQ(taps[k], taps[taps.size() - 1 - k]);  // symmetric: zero phase
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(taps_gain(taps, 0.0, kRate), 1.0, 1e-12);
  for (double f = 0.25; f <= 5.0; f += 0.25)  // gait's fundamental and harmonics pass
    EXPECT_NEAR(taps_gain(taps, f, kRate), 1.0, 6e-4) << f;
  EXPECT_NEAR(taps_gain(taps, 8.0, kRate), 0.5, 0.02);  // the cutoff: half amplitude
  for (double f = 14.0; f <= kRate / 2; f += 0.25)
    EXPECT_LT(taps_gain(taps, f, kRate), 3e-4) << f;  // Kaiser beta 6: below -70 dB
  // beta 0 is the rectangular window: the plain truncated sinc.
  const auto plain = lowpass_taps(10.0, kRate, 5, 0.0);
  const double wc = 2.0 * std::numbers::pi * 10.0 / kRate;
  double plain_sum = 0.0;
  for (int k = -5; k <= 5; ++k)
    plain_sum += k == 0 ? wc / std::numbers::pi : std::sin(wc * k) / (std::numbers::pi * k);
  EXPECT_NEAR(plain[7], std::sin(2 * wc) / (2 * std::numbers::pi) / plain_sum, 1e-15);
  EXPECT_THROW(lowpass_taps(0.0, kRate, 28, 6.0), std::exception);
  EXPECT_THROW(lowpass_taps(50.0, kRate, 28, 6.0), std::exception);
  EXPECT_THROW(lowpass_taps(10.0, kRate, 0, 6.0), std::exception);
  EXPECT_THROW(lowpass_taps(10.0, kRate, 28, -1.0), std::exception);
}

TEST(FieldSmoother, StreamsEveryFrameOnceAsADirectConvolution) {
  FieldSmoother s;
  const int h = s.delay_frames();
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  const int n = 500;
  std::vector<PairRatios> in(n);
  for (auto& z : in)
    for (auto& v : z) v = {g(rng), g(rng)};
  std::vector<PairRatios> out(n);
  std::vector<int> seen(n, 0);
  std::int64_t last = -1;
  auto sink = [&](std::int64_t f, const PairRatios& z, bool valid) {
    EXPECT_TRUE(valid);
    EXPECT_EQ(f, last + 1);  // in order
    last = f;
    out[static_cast<std::size_t>(f)] = z;
    ++seen[static_cast<std::size_t>(f)];
  };
  for (int f = 0; f < n; ++f) {
    s.push(in[static_cast<std::size_t>(f)], true, sink);
    EXPECT_EQ(last, f - h < 0 ? -1 : f - h);  // h frames of delay
  }
  s.finish(sink);
  for (int f = 0; f < n; ++f) EXPECT_EQ(seen[static_cast<std::size_t>(f)], 1) << f;
  const auto& taps = s.taps();
  for (int f = h; f < n - h; ++f)
    for (int e = 0; e < 9; ++e) {
      std::complex<double> want = 0.0;
      for (int k = -h; k <= h; ++k)
        want += taps[static_cast<std::size_t>(k + h)] * in[static_cast<std::size_t>(f + k)][e];
      EXPECT_LT(std::abs(out[static_cast<std::size_t>(f)][e] - want), 1e-12) << f;
    }
}

TEST(FieldSmoother, AToneKeepsItsPhaseAndLosesOnlyItsStopBand) {
  for (const double f_hz : {2.0, 25.0}) {
    FieldSmoother s;
    // A symmetric filter's response is real: sum_k h_k cos(w k), its sign
    // included (stop-band lobes alternate).
    const int h = s.delay_frames();
    double gain = 0.0;
    for (int k = -h; k <= h; ++k)
      gain += s.taps()[static_cast<std::size_t>(k + h)] *
              std::cos(2.0 * std::numbers::pi * f_hz / kRate * k);
    EXPECT_NEAR(std::abs(gain), taps_gain(s.taps(), f_hz, kRate), 1e-15);
    const int n = 400;
    std::vector<double> out(n, 0.0);
    auto sink = [&](std::int64_t f, const PairRatios& z, bool) {
      out[static_cast<std::size_t>(f)] = z[4].real();
    };
    auto x = [&](int f) { return std::cos(2.0 * std::numbers::pi * f_hz / kRate * f + 0.3); };
    for (int f = 0; f < n; ++f) {
      PairRatios z{};
      z[4] = x(f);
      s.push(z, true, sink);
    }
    s.finish(sink);
    for (int f = 60; f < n - 60; ++f)
      EXPECT_NEAR(out[static_cast<std::size_t>(f)], gain * x(f), 1e-12);
    if (f_hz > 10.0) {
      EXPECT_LT(std::abs(gain), 0.006);
    } else {
      EXPECT_GT(gain, 0.999);
    }
  }
}

TEST(FieldSmoother, GapsAndEndsRenormalizeAndAnNaFrameStaysNa) {
  FieldSmoother s;
  const int n = 200;
  PairRatios c{};
  for (int e = 0; e < 9; ++e) c[static_cast<std::size_t>(e)] = {0.1 * (e + 1), -0.05 * e};
  std::vector<int> valid_out(n, -1);
  auto sink = [&](std::int64_t f, const PairRatios& z, bool valid) {
    valid_out[static_cast<std::size_t>(f)] = valid ? 1 : 0;
    if (!valid) return;
    for (int e = 0; e < 9; ++e)
      EXPECT_LT(std::abs(z[static_cast<std::size_t>(e)] - c[static_cast<std::size_t>(e)]), 1e-12)
          << f;
  };
  auto is_gap = [](int f) { return (f >= 50 && f < 60) || f == 120; };
  for (int f = 0; f < n; ++f) {
    PairRatios z = c;
    if (is_gap(f)) z[0] = {1e9, 0.0};  // garbage behind the n/a flag: never used
    s.push(z, !is_gap(f), sink);
  }
  s.finish(sink);
  for (int f = 0; f < n; ++f)
    EXPECT_EQ(valid_out[static_cast<std::size_t>(f)], is_gap(f) ? 0 : 1) << f;
}

// The offline form (calibrate's recordings): the streaming filter's frames,
// and an n/a frame keeps its own ratio (the series' validity says n/a).
TEST(FieldSmoother, ASeriesAtOnceIsTheStreamingFilter) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  const int n = 300;
  std::vector<PairRatios> in(n);
  std::vector<std::uint8_t> valid(n, 1);
  for (auto& z : in)
    for (auto& v : z) v = {g(rng), g(rng)};
  for (int f = 100; f < 110; ++f) valid[static_cast<std::size_t>(f)] = 0;
  const auto whole = smooth_series(in, valid, offline_smoothing(kRate));
  FieldSmoother s(offline_smoothing(kRate));
  std::vector<PairRatios> streamed(n);
  auto sink = [&](std::int64_t f, const PairRatios& z, bool) {
    streamed[static_cast<std::size_t>(f)] = z;
  };
  for (int f = 0; f < n; ++f) s.push(in[static_cast<std::size_t>(f)], valid[f] != 0, sink);
  s.finish(sink);
  for (int f = 0; f < n; ++f)
    for (int e = 0; e < 9; ++e) {
      const auto want = valid[static_cast<std::size_t>(f)]
                            ? streamed[static_cast<std::size_t>(f)][e]
                            : in[static_cast<std::size_t>(f)][e];
      EXPECT_EQ(whole[static_cast<std::size_t>(f)][e], want) << f;
    }
  EXPECT_THROW(smooth_series(in, std::vector<std::uint8_t>(3, 1), {}), std::exception);
  EXPECT_EQ(parse_estimator("precise"), Estimator::kPrecise);
  EXPECT_STREQ(estimator_name(parse_estimator("paper")), "paper");
  EXPECT_THROW(parse_estimator("Precise"), std::exception);
}

}  // namespace
}  // namespace metrack::estimator
