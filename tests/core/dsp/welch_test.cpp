// Welch spectra against analytic densities and a known LTI system.
#include "core/dsp/welch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/dsp/biquad.h"
#include "core/dsp/peak_filter.h"
#include "core/error.h"
#include "core/sim/random.h"
#include "core/units.h"

namespace metrack::dsp {
namespace {

constexpr double kFs = 48000.0;

std::vector<double> sine(double amplitude, double f_hz, std::size_t n, double phase = 0.3) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = amplitude * std::cos(kTwoPi * f_hz * static_cast<double>(i) / kFs + phase);
  return x;
}

TEST(Welch, DefaultsAreQuarterHertzBinsHalfOverlap) {
  Welch w(WelchConfig{});
  EXPECT_EQ(w.segment_length(), 192000u);
  EXPECT_EQ(w.hop(), 96000u);
  EXPECT_DOUBLE_EQ(w.bin_hz(), 0.25);
}

TEST(Welch, SegmentCountFollowsHop) {
  WelchConfig c;
  c.segment_s = 0.1;  // 4800 samples, hop 2400
  Welch w(c);
  w.push(std::vector<double>(4800 + 3 * 2400 + 100, 0.0));
  EXPECT_EQ(w.segments(), 4u);
}

TEST(Welch, SinePowerAndPeakDensity) {
  // A sine of amplitude A carries power A^2/2; the Hann window's equivalent
  // noise bandwidth is 1.5 bins, so a bin-centred sine's peak density is
  // (A^2/2) / (1.5 df).
  WelchConfig c;
  c.segment_s = 0.5;  // 2 Hz bins
  const double a = 0.7;
  for (const double f : {1000.0, 1000.7}) {  // on a bin, and between bins
    Welch w(c);
    w.push(sine(a, f, 48000 * 5));
    const std::vector<double> p = w.psd();
    const double df = w.bin_hz();
    const auto centre = static_cast<std::size_t>(std::lround(f / df));
    double power = 0.0;
    for (std::size_t k = centre - 10; k <= centre + 10; ++k) power += p[k] * df;
    EXPECT_NEAR(power, a * a / 2.0, 1e-4 * a * a) << f;
    if (f == 1000.0) {
      EXPECT_NEAR(std::sqrt(p[centre]), a / std::sqrt(2.0 * 1.5 * df), 1e-6);
    }
  }
}

TEST(Welch, WhiteNoiseDensity) {
  // Unit-variance white noise scaled by sigma has the one-sided density
  // sigma^2 / (fs/2), i.e. ASD = sigma sqrt(2/fs), flat.
  WelchConfig c;
  c.segment_s = 0.25;
  Welch w(c);
  sim::Rng rng(3);
  const double sigma = 0.3;
  std::vector<double> x(48000 * 20);
  for (double& v : x) v = sigma * rng.normal();
  w.push(x);
  const std::vector<double> a = w.asd();
  const double expected = sigma * std::sqrt(2.0 / kFs);
  double mean = 0.0;
  int n = 0;
  for (std::size_t k = 10; k + 10 < a.size(); ++k, ++n) mean += a[k] * a[k];
  EXPECT_NEAR(std::sqrt(mean / n), expected, 0.01 * expected);
  // and flat: the 1-6 kHz and 16-21 kHz averages agree.
  auto band = [&](double lo, double hi) {
    double s = 0.0;
    int m = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (k * w.bin_hz() >= lo && k * w.bin_hz() < hi) s += a[k] * a[k], ++m;
    return std::sqrt(s / m);
  };
  EXPECT_NEAR(band(1000, 6000) / band(16000, 21000), 1.0, 0.03);
}

TEST(Welch, StreamingIsIndependentOfBlockSize) {
  WelchConfig c;
  c.segment_s = 0.1;
  sim::Rng rng(5);
  std::vector<double> x(30000), v(30000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = rng.normal(), v[i] = rng.normal();
  Welch whole(c, 2), pieces(c, 2);
  whole.push(x, v);
  for (std::size_t i = 0, step = 1; i < x.size(); i += step, step = step * 3 % 4093 + 1) {
    const std::size_t n = std::min(step, x.size() - i);
    pieces.push(std::span(x).subspan(i, n), std::span(v).subspan(i, n));
  }
  const CrossSpectra a = whole.spectra(), b = pieces.spectra();
  ASSERT_EQ(a.segments, b.segments);
  for (std::size_t k = 0; k < a.psd_y.size(); ++k) {
    EXPECT_EQ(a.psd_y[k], b.psd_y[k]);
    EXPECT_EQ(a.csd_yv[k], b.csd_yv[k]);
  }
}

// reset() forgets everything before it: a reused estimator gives, bit for
// bit, what a fresh one gives for the same input (and nothing of the old).
TEST(Welch, AResetEstimatorEqualsAFreshOne) {
  WelchConfig c;
  c.segment_s = 0.1;
  sim::Rng rng(9);
  std::vector<double> old_y(17001), old_v(17001), y(24000), v(24000);
  for (std::size_t i = 0; i < old_y.size(); ++i)
    old_y[i] = 5.0 * rng.normal(), old_v[i] = rng.normal();
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = rng.normal(), v[i] = rng.normal();
  Welch reused(c, 2), fresh(c, 2);
  reused.push(old_y, old_v);  // ends part-way into a segment
  reused.reset();
  EXPECT_EQ(reused.segments(), 0u);
  reused.push(y, v);
  fresh.push(y, v);
  const CrossSpectra a = reused.spectra(), b = fresh.spectra();
  ASSERT_EQ(a.segments, b.segments);
  ASSERT_GT(a.segments, 0u);
  for (std::size_t k = 0; k < a.psd_y.size(); ++k) {
    EXPECT_EQ(a.psd_y[k], b.psd_y[k]);
    EXPECT_EQ(a.psd_v[k], b.psd_v[k]);
    EXPECT_EQ(a.csd_yv[k], b.csd_yv[k]);
  }
}

TEST(Welch, TransferFunctionOfAKnownBiquad) {
  // y = biquad(v), v white: S_yv / S_vv = the biquad's response, |.|^2 coherence 1.
  const dsp::BiquadCoefficients h = dsp::peak_filter({2000.0, 300.0, 12.0, kFs});
  WelchConfig c;
  c.segment_s = 0.25;
  Welch w(c, 2);
  sim::Rng rng(11);
  dsp::BiquadState state;
  std::vector<double> v(48000 * 10), y(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = rng.normal();
    y[i] = state.process(h, v[i]);
  }
  w.push(y, v);
  const double s_ref = 1.0;  // volts per "tesla": H in the biquad's own units
  const TransferEstimate t = transfer_function(w.spectra(), s_ref);
  for (std::size_t k = 0; k < t.frequency_hz.size(); ++k) {
    const double f = t.frequency_hz[k];
    if (f < 200.0 || f > 20000.0) continue;
    const std::complex<double> truth = h.response(kTwoPi * f / kFs);
    EXPECT_NEAR(std::abs(t.h_v_per_t[k] / truth), 1.0, 0.01) << f;
    EXPECT_NEAR(std::arg(t.h_v_per_t[k] / truth), 0.0, deg_to_rad(0.5)) << f;
    EXPECT_NEAR(t.asd_ratio_v_per_t[k] / std::abs(truth), 1.0, 0.01) << f;
    EXPECT_GT(t.coherence[k], 0.999) << f;
  }
}

TEST(Welch, ReferenceSensitivityConvertsToTesla) {
  // The same signal read through a reference of sensitivity s: H gains s.
  WelchConfig c;
  c.segment_s = 0.1;
  Welch w(c, 2);
  sim::Rng rng(2);
  std::vector<double> v(20000), y(20000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = rng.normal(), y[i] = 3.0 * v[i];
  w.push(y, v);
  const TransferEstimate t = transfer_function(w.spectra(), 2e4);
  EXPECT_NEAR(std::abs(t.h_v_per_t[100]), 3.0 * 2e4, 1e-6 * 6e4);
  EXPECT_NEAR(t.asd_v_t_per_rthz[100], std::sqrt(w.spectra().psd_v[100]) / 2e4, 1e-15);
}

TEST(Welch, NoisyOutputLowersCoherence) {
  WelchConfig c;
  c.segment_s = 0.1;
  Welch w(c, 2);
  sim::Rng rng(9);
  std::vector<double> v(48000 * 5), y(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = rng.normal(), y[i] = v[i] + rng.normal();
  w.push(y, v);
  const TransferEstimate t = transfer_function(w.spectra(), 1.0);
  double mean = 0.0;
  for (std::size_t k = 10; k < 2000; ++k) mean += t.coherence[k];
  EXPECT_NEAR(mean / 1990.0, 0.5, 0.03);  // equal signal and noise power
}

TEST(Welch, BadConfigurationsThrow) {
  WelchConfig c;
  c.overlap = 1.0;
  EXPECT_THROW(Welch{c}, Error);
  c = WelchConfig{};
  c.segment_s = 0.0;
  EXPECT_THROW(Welch{c}, Error);
  EXPECT_THROW(Welch(WelchConfig{}, 3), Error);
  Welch w(WelchConfig{}, 2);
  EXPECT_THROW(transfer_function(w.spectra(), 0.0), Error);
  EXPECT_THROW(transfer_function(w.spectra(), -1.0), Error);
}

}  // namespace
}  // namespace metrack::dsp
