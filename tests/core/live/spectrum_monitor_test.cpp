// SpectrumMonitor: live ASDs from raw frames through core's Welch estimator.
#include "core/live/spectrum_monitor.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/units.h"

namespace metrack::live {
namespace {

constexpr double kFs = 48000.0;
constexpr int kChannels = 3;
constexpr int kFrame = 512;

// Channel 0: a cosine of amplitude `a` at f; channel 1: white noise of
// standard deviation sigma; channel 2: NaN (a broken input).
std::vector<float> frames(int count, std::int64_t first_sample, double f, double a, double sigma,
                          std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<float> out(static_cast<std::size_t>(count) * kFrame * kChannels);
  for (int i = 0; i < count * kFrame; ++i) {
    const double t = static_cast<double>(first_sample + i) / kFs;
    out[static_cast<std::size_t>(i) * kChannels + 0] = static_cast<float>(a * std::cos(kTwoPi * f * t));
    out[static_cast<std::size_t>(i) * kChannels + 1] = static_cast<float>(noise(rng));
    out[static_cast<std::size_t>(i) * kChannels + 2] = std::nanf("");
  }
  return out;
}

SpectrumConfig config() {
  SpectrumConfig c;
  c.sample_rate_hz = kFs;
  c.input_full_scale_v = 2.0;  // a sample of 1.0 is 2 V
  c.average_s = 1.0;
  return c;
}

// ---- shape and edges -------------------------------------------------------

TEST(SpectrumMonitor, ReportsOnlyTheBandAndNothingBeforeOneSegment) {
  SpectrumMonitor m(config());
  m.set_channels({0, 1});
  EXPECT_FALSE(m.compute());  // empty
  std::mt19937 rng(1);
  const auto a = frames(10, 0, 7500.0, 0.1, 0.01, rng);  // 5120 samples < 16384
  m.push(a.data(), 10 * kFrame, kChannels);
  EXPECT_FALSE(m.compute());
  ASSERT_FALSE(m.frequency_hz().empty());
  EXPECT_GE(m.frequency_hz().front(), 6000.0);
  EXPECT_LE(m.frequency_hz().back(), 9000.0);
  EXPECT_NEAR(m.frequency_hz()[1] - m.frequency_hz()[0], kFs / 16384.0, 1e-9);
  EXPECT_EQ(m.index_of(1), 1);
  EXPECT_EQ(m.index_of(2), -1);
}

// ---- values ----------------------------------------------------------------

TEST(SpectrumMonitor, ToneAndWhiteNoiseHaveTheirKnownDensities) {
  SpectrumMonitor m(config());
  m.set_channels({0, 1, 2, 7});  // 7 does not exist in these frames: skipped
  std::mt19937 rng(2);
  constexpr double kAmplitude = 0.1, kSigma = 0.01;
  const int n = 200;  // 2.1 s
  const auto a = frames(n, 0, 7512.5, kAmplitude, kSigma, rng);
  for (int k = 0; k < n; ++k)
    m.push(a.data() + static_cast<std::size_t>(k) * kFrame * kChannels, kFrame, kChannels);
  ASSERT_TRUE(m.compute());
  // 1 s at 16384-sample segments, 50 % overlap: floor((48000 - 16384) / 8192) + 1.
  EXPECT_EQ(m.segments(), 4u);
  const auto& f = m.frequency_hz();
  // The tone's power (A^2/2, in volts: x 2 V full scale) is the PSD summed over its lobe.
  double power = 0.0;
  for (std::size_t k = 0; k < f.size(); ++k)
    if (std::abs(f[k] - 7512.5) < 15.0) power += m.psd_v2_per_hz(0)[k] * m.bin_hz();
  const double expected = 0.5 * std::pow(2.0 * kAmplitude, 2);
  EXPECT_NEAR(power / expected, 1.0, 0.01);
  // White noise: one-sided PSD 2 sigma^2 / fs, within the scatter of 4 segments.
  double mean = 0.0;
  for (double p : m.psd_v2_per_hz(1)) mean += p;
  mean /= static_cast<double>(f.size());
  EXPECT_NEAR(mean / (2.0 * std::pow(2.0 * kSigma, 2) / kFs), 1.0, 0.05);
  // NaN input reads as silence, not as NaN spectra.
  for (double v : m.asd_v_per_rthz(2)) ASSERT_EQ(v, 0.0);
  // A longer average takes more segments; a channel set change clears history.
  m.set_average_s(2.0);
  ASSERT_TRUE(m.compute());
  EXPECT_GT(m.segments(), 4u);
  m.set_channels({1});
  EXPECT_FALSE(m.compute());
}

TEST(SpectrumMonitor, AverageIsClampedToOneSegmentAndTheHistory) {
  SpectrumMonitor m(config());
  m.set_average_s(0.0);
  EXPECT_NEAR(m.average_s(), 16384.0 / kFs, 1e-12);
  m.set_average_s(1e9);
  EXPECT_DOUBLE_EQ(m.average_s(), m.config().max_average_s);
}

}  // namespace
}  // namespace metrack::live
