// The precise estimator's spectral stage (core/estimator/spectral_wiener.h)
// against known series: noiseless ones pass unchanged; the noise of a 40 ms
// box (simulated at the sample rate and taken every frame) leaves a static
// series and the gaps between a tone's lines, while the tone keeps its
// amplitude; n/a frames stay n/a.
#include "core/estimator/spectral_wiener.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/estimator/field_smoother.h"

namespace metrack::estimator {
namespace {

constexpr double kRate = 93.75;
constexpr int kFrameSize = 512, kWindow = 1920;  // 48 kHz: 10.7 ms frames, 40 ms window

SpectralWienerOptions options() {
  SpectralWienerOptions o;
  const FieldSmootherOptions s = offline_smoothing(kRate);
  o.smoother_taps = lowpass_taps(s.cutoff_hz, kRate, s.half_taps, s.kaiser_beta);
  return o;
}

// White noise through a 1920-sample box, taken every 512 samples: the noise
// the matched filter leaves on every frame (independent of this code's model).
std::vector<double> box_noise(int frames, double sd, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> white(0.0, 1.0);
  const int samples = frames * kFrameSize + kWindow;
  std::vector<double> cumulative(static_cast<std::size_t>(samples) + 1, 0.0);
  for (int k = 0; k < samples; ++k) cumulative[k + 1] = cumulative[k] + white(rng);
  std::vector<double> out(static_cast<std::size_t>(frames));
  const double scale = sd / std::sqrt(static_cast<double>(kWindow));
  for (int n = 0; n < frames; ++n) {
    const int end = n * kFrameSize + kWindow;
    out[n] = scale * (cumulative[end] - cumulative[end - kWindow]);
  }
  return out;
}

// The field smoothing's zero-phase FIR on a plain series (renormalized at the ends).
std::vector<double> smooth(const std::vector<double>& x, const std::vector<double>& taps) {
  const int half = static_cast<int>(taps.size() / 2), n = static_cast<int>(x.size());
  std::vector<double> y(x.size());
  for (int i = 0; i < n; ++i) {
    double s = 0.0, w = 0.0;
    for (int k = -half; k <= half; ++k)
      if (i + k >= 0 && i + k < n) {
        s += taps[k + half] * x[i + k];
        w += taps[k + half];
      }
    y[i] = s / w;
  }
  return y;
}

double rms_error(const std::vector<double>& a, const std::vector<double>& b, int skip) {
  double s = 0.0;
  int n = 0;
  for (std::size_t i = skip; i + skip < a.size(); ++i) {
    s += (a[i] - b[i]) * (a[i] - b[i]);
    ++n;
  }
  return std::sqrt(s / n);
}

std::vector<double> gait_like(int frames) {  // 0.30 m + lines at 0.9, 1.8 and 3.6 Hz
  std::vector<double> x(static_cast<std::size_t>(frames));
  for (int n = 0; n < frames; ++n) {
    const double t = n / kRate;
    x[n] = 0.30 + 0.04 * std::sin(2 * std::numbers::pi * 0.9 * t) +
           0.01 * std::sin(2 * std::numbers::pi * 1.8 * t + 0.3) +
           0.004 * std::sin(2 * std::numbers::pi * 3.6 * t + 1.1);
  }
  return x;
}

TEST(SpectralWiener, ANoiselessSeriesPassesUnchanged) {
  const auto x = gait_like(1875);
  const auto y = spectral_wiener(x, x, options());
  ASSERT_EQ(y.size(), x.size());
  for (std::size_t n = 0; n < x.size(); ++n) EXPECT_NEAR(y[n], x[n], 1e-12) << n;
}

TEST(SpectralWiener, AStaticSeriesLosesMostOfItsNoise) {
  const int frames = 938;  // 10 s
  const auto noise = box_noise(frames, 0.003, 5);
  std::vector<double> raw(noise.size());
  for (std::size_t n = 0; n < raw.size(); ++n) raw[n] = 0.40 + noise[n];
  const SpectralWienerOptions o = options();
  const auto smoothed = smooth(raw, o.smoother_taps);
  const auto y = spectral_wiener(smoothed, raw, o);
  const std::vector<double> truth(raw.size(), 0.40);
  const double before = rms_error(smoothed, truth, 0), after = rms_error(y, truth, 0);
  EXPECT_LT(after, before / 3.0) << "smoothed " << before << " m, filtered " << after << " m";
}

TEST(SpectralWiener, GaitLikeLinesKeepTheirAmplitudeAndLoseTheNoiseBetweenThem) {
  const int frames = 1875;  // 20 s
  const auto truth = gait_like(frames);
  const auto noise = box_noise(frames, 0.003, 9);
  std::vector<double> raw(truth.size());
  for (std::size_t n = 0; n < raw.size(); ++n) raw[n] = truth[n] + noise[n];
  const SpectralWienerOptions o = options();
  const auto smoothed = smooth(raw, o.smoother_taps);
  const auto y = spectral_wiener(smoothed, raw, o);
  const double before = rms_error(smoothed, truth, 50), after = rms_error(y, truth, 50);
  EXPECT_LT(after, 0.75 * before) << "smoothed " << before << " m, filtered " << after << " m";
  // The 0.9 Hz line's amplitude (its projection over whole cycles) is kept.
  double c = 0.0, s = 0.0;
  const int cycles_frames = static_cast<int>(std::round(18 / 0.9 * kRate));  // 18 cycles
  for (int n = 0; n < cycles_frames; ++n) {
    const double ph = 2 * std::numbers::pi * 0.9 * n / kRate;
    c += (y[n] - 0.30) * std::cos(ph);
    s += (y[n] - 0.30) * std::sin(ph);
  }
  EXPECT_NEAR(2.0 * std::hypot(c, s) / cycles_frames, 0.04, 0.04 * 0.03);
}

TEST(SpectralWiener, NaFramesStayNaAndShortOrMismatchedSeriesAreHandled) {
  auto x = gait_like(1875);
  for (int n = 600; n < 640; ++n) x[n] = std::nan("");
  const auto y = spectral_wiener(x, x, options());
  for (std::size_t n = 0; n < x.size(); ++n) EXPECT_EQ(std::isnan(y[n]), std::isnan(x[n])) << n;
  const std::vector<double> short_series(100, 0.3);
  EXPECT_EQ(spectral_wiener(short_series, short_series, options()), short_series);
  EXPECT_THROW(spectral_wiener(x, short_series, options()), std::exception);
}

}  // namespace
}  // namespace metrack::estimator
