// Band-limited noise stimulus: level, band, determinism.
#include "core/characterization/stimulus.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/dsp/welch.h"
#include "core/error.h"

namespace metrack::characterization {
namespace {

std::vector<double> generate(const StimulusConfig& c, std::size_t n) {
  BandLimitedNoise noise(c);
  std::vector<double> x(n);
  noise.generate(x);
  return x;
}

TEST(Stimulus, RmsAsSet) {
  StimulusConfig c;
  c.rms = 0.25;
  const std::vector<double> x = generate(c, 48000 * 20);
  double sq = 0.0;
  for (const double v : x) sq += v * v;
  EXPECT_NEAR(std::sqrt(sq / x.size()), 0.25, 0.25 * 0.01);
}

TEST(Stimulus, EnergyStaysInsideTheBand) {
  StimulusConfig c;
  c.rms = 1.0;
  dsp::WelchConfig wc;
  wc.segment_s = 0.5;
  dsp::Welch w(wc);
  w.push(generate(c, 48000 * 20));
  const std::vector<double> asd = w.asd();
  auto level = [&](double lo, double hi) {  // RMS density over [lo, hi)
    double s = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < asd.size(); ++k) {
      const double f = k * w.bin_hz();
      if (f >= lo && f < hi) s += asd[k] * asd[k], ++n;
    }
    return std::sqrt(s / n);
  };
  const double inside = level(6500.0, 8500.0);
  // Flat inside: a 3 kHz wide band of unit RMS has density 1/sqrt(3000).
  EXPECT_NEAR(inside, 1.0 / std::sqrt(3000.0), 0.05 / std::sqrt(3000.0));
  // Well below outside: 20 dB within 1.5 kHz of the edges, 50 dB an octave away.
  EXPECT_LT(level(4000.0, 4500.0), 0.1 * inside);
  EXPECT_LT(level(10500.0, 11000.0), 0.1 * inside);
  EXPECT_LT(level(1000.0, 3000.0), 0.003 * inside);
  EXPECT_LT(level(18000.0, 23000.0), 0.003 * inside);
}

TEST(Stimulus, EdgesAreMinusThreeDecibels) {
  const BandLimitedNoise noise(StimulusConfig{});
  const double mid = noise.shaping_magnitude(7500.0);
  EXPECT_NEAR(noise.shaping_magnitude(6000.0) / mid, 1.0 / std::sqrt(2.0), 0.01);
  EXPECT_NEAR(noise.shaping_magnitude(9000.0) / mid, 1.0 / std::sqrt(2.0), 0.01);
}

TEST(Stimulus, DeterministicPerSeed) {
  StimulusConfig c;
  c.seed = 42;
  const std::vector<double> a = generate(c, 10000), b = generate(c, 10000);
  EXPECT_EQ(a, b);
  c.seed = 43;
  const std::vector<double> d = generate(c, 10000);
  EXPECT_NE(a, d);
}

TEST(Stimulus, StreamingEqualsOneBlock) {
  const StimulusConfig c;
  const std::vector<double> whole = generate(c, 5000);
  BandLimitedNoise noise(c);
  std::vector<double> pieces;
  for (std::size_t n : {1u, 999u, 4000u}) {
    std::vector<double> part(n);
    noise.generate(part);
    pieces.insert(pieces.end(), part.begin(), part.end());
  }
  EXPECT_EQ(whole, pieces);
}

TEST(Stimulus, ConfigurableBand) {
  StimulusConfig c;
  c.low_hz = 2000.0;
  c.high_hz = 3000.0;
  const BandLimitedNoise noise(c);
  EXPECT_GT(noise.shaping_magnitude(2500.0), 100.0 * noise.shaping_magnitude(7500.0));
}

TEST(Stimulus, BadBandThrows) {
  StimulusConfig c;
  c.low_hz = 9000.0;
  c.high_hz = 6000.0;
  EXPECT_THROW(BandLimitedNoise{c}, Error);
  c = StimulusConfig{};
  c.high_hz = 30000.0;
  EXPECT_THROW(BandLimitedNoise{c}, Error);
  c = StimulusConfig{};
  c.order = 3;
  EXPECT_THROW(BandLimitedNoise{c}, Error);
}

}  // namespace
}  // namespace metrack::characterization
