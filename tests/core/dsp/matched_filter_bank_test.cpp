#include "core/dsp/matched_filter_bank.h"

#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/tolerances.h"

namespace metrack::dsp {
namespace {

using RowMatrix = MatchedFilterBank::RowMatrix;
constexpr double kFs = 48000.0;
const std::vector<double> kCarriers = {7425, 7475, 7525, 7575, 7625, 7675};

// Channel c carries every carrier k with amplitude amp[c][k] and phase ph[c][k]:
// v[n] = sum_k amp cos(2 pi f_k n / fs + ph). The expected phasor is amp*e^{j ph}.
struct Tones {
  std::vector<std::vector<double>> amp, ph;
  double at(int c, SampleIndex n) const {
    double v = 0;
    for (std::size_t k = 0; k < kCarriers.size(); ++k)
      v += amp[c][k] * std::cos(kTwoPi * kCarriers[k] * static_cast<double>(n) / kFs + ph[c][k]);
    return v;
  }
};

Tones random_tones(int channels, unsigned seed) {
  Tones t;
  std::srand(seed);
  for (int c = 0; c < channels; ++c) {
    t.amp.emplace_back();
    t.ph.emplace_back();
    for (std::size_t k = 0; k < kCarriers.size(); ++k) {
      // Signed amplitudes over four decades: sign as a phase of pi.
      const double mag = std::pow(10.0, -4.0 * std::rand() / RAND_MAX);
      t.amp[c].push_back(std::rand() % 2 ? mag : -mag);
      t.ph[c].push_back(2.0 * kPi * std::rand() / RAND_MAX - kPi);
    }
  }
  return t;
}

TEST(MatchedFilterBank, RecoversSixSimultaneousCarriersAndPhaseIsStable) {
  const int channels = 3, frame = 512, L = 1920;
  const Tones tones = random_tones(channels, 7);
  MatchedFilterBank bank(L, frame, kFs, kCarriers, channels, {});
  RowMatrix x(frame, channels), none(frame, 0);
  std::vector<std::complex<double>> first;
  for (int f = 0; f < 40; ++f) {
    const SampleIndex start = static_cast<SampleIndex>(f) * frame;
    for (int n = 0; n < frame; ++n)
      for (int c = 0; c < channels; ++c) x(n, c) = tones.at(c, start + n);
    bank.push_frame(x, none, start);
    EXPECT_EQ(bank.window_full(), start + frame >= L);
    if (!bank.window_full()) continue;
    for (int c = 0; c < channels; ++c)
      for (int k = 0; k < 6; ++k) {
        const std::complex<double> want = std::polar(tones.amp[c][k], tones.ph[c][k]);
        const std::complex<double> got = bank.element_phasor(c, k);
        ASSERT_LT(std::abs(got - want) / std::abs(want), test::kDemodRelative)
            << "frame " << f << " channel " << c << " carrier " << k;
      }
  }
}

TEST(MatchedFilterBank, NeighbouringCarrierGivesZero) {
  const int frame = 512, L = 1920;
  MatchedFilterBank bank(L, frame, kFs, kCarriers, 1, {});
  RowMatrix x(frame, 1), none(frame, 0);
  for (int f = 0; f < 6; ++f) {
    for (int n = 0; n < frame; ++n)
      x(n, 0) = std::cos(kTwoPi * 7475.0 * (f * frame + n) / kFs + 0.3);
    bank.push_frame(x, none, static_cast<SampleIndex>(f) * frame);
  }
  EXPECT_NEAR(std::abs(bank.element_phasor(0, 1)), 1.0, 1e-12);
  for (int k : {0, 2, 3, 4, 5}) EXPECT_LT(std::abs(bank.element_phasor(0, k)), 1e-12) << k;
}

TEST(MatchedFilterBank, BlockSumsEqualDirectSumForAnyHop) {
  // frame 500 and L 1920 share only 20 samples: 96 blocks per window. A carrier
  // that is not a whole number of cycles in L still gives the direct sum.
  const int frame = 500, L = 1920;
  const std::vector<double> carriers = {7431.7, 7500.0};
  MatchedFilterBank bank(L, frame, kFs, carriers, 1, {1});
  EXPECT_EQ(bank.block_size(), 20);
  std::vector<double> v;
  RowMatrix x(frame, 1), s(frame, 1);
  for (int f = 0; f < 12; ++f) {
    for (int n = 0; n < frame; ++n) {
      const double t = static_cast<double>(f * frame + n);
      x(n, 0) = std::sin(0.001 * t) + 0.5 * std::cos(kTwoPi * 7431.7 * t / kFs);
      s(n, 0) = x(n, 0);
      v.push_back(x(n, 0));
    }
    bank.push_frame(x, s, static_cast<SampleIndex>(f) * frame);
    if (!bank.window_full()) continue;
    const SampleIndex end = static_cast<SampleIndex>(v.size());
    for (int k = 0; k < 2; ++k) {
      std::complex<double> direct = 0;
      for (SampleIndex n = end - L; n < end; ++n)
        direct += v[n] * std::polar(1.0, -kTwoPi * carriers[k] * static_cast<double>(n) / kFs);
      direct *= 2.0 / L;
      EXPECT_LT(std::abs(bank.element_phasor(0, k) - direct), 1e-11) << f << " " << k;
    }
    std::complex<double> direct = 0;
    for (SampleIndex n = end - L; n < end; ++n)
      direct += v[n] * std::polar(1.0, -kTwoPi * carriers[1] * static_cast<double>(n) / kFs);
    EXPECT_LT(std::abs(bank.shunt_phasor(0) - direct * (2.0 / L)), 1e-11);
  }
}

// The slope fit (amplitude_slopes): carriers whose amplitudes change
// linearly over the window, as limbs move. The plain sums take leakage from
// the neighbours' trends (two cycles apart in 40 ms: ~1/(4 pi) of the change
// over the window); the joint fit gives each amplitude at the window's centre
// to within the neglected images (~1/3700 of the change). Steady carriers: the
// fit equals the plain sums. Both the 12-channel fast path and the general one.
TEST(MatchedFilterBank, TheSlopeFitRemovesTheLeakageOfChangingAmplitudes) {
  const int frame = 512, L = 1920;
  for (const int channels : {3, 12}) {
    const Tones tones = random_tones(channels, 11);
    // Each amplitude changes by up to 20 % of the largest over one window.
    std::vector<std::vector<double>> slope(channels);
    double largest = 0.0;
    for (int c = 0; c < channels; ++c)
      for (int k = 0; k < 6; ++k) largest = std::max(largest, std::abs(tones.amp[c][k]));
    std::srand(5);
    for (int c = 0; c < channels; ++c)
      for (int k = 0; k < 6; ++k)
        slope[c].push_back(0.2 * largest / L * (2.0 * std::rand() / RAND_MAX - 1.0));
    const SampleIndex t0 = 4000;  // amplitude amp at sample t0
    auto amplitude = [&](int c, int k, double n) {
      return tones.amp[c][k] + slope[c][k] * (n - t0);
    };
    MatchedFilterBank bank(L, frame, kFs, kCarriers, channels, {}, true);
    MatchedFilterBank steady(L, frame, kFs, kCarriers, channels, {}, true);
    ASSERT_TRUE(bank.amplitude_slopes());
    RowMatrix x(frame, channels), xs(frame, channels), none(frame, 0);
    double worst_fit = 0.0, worst_plain = 0.0, worst_steady = 0.0;
    for (int f = 0; f < 16; ++f) {
      const SampleIndex start = static_cast<SampleIndex>(f) * frame;
      for (int n = 0; n < frame; ++n)
        for (int c = 0; c < channels; ++c) {
          double v = 0.0;
          for (int k = 0; k < 6; ++k)
            v += amplitude(c, k, static_cast<double>(start + n)) *
                 std::cos(kTwoPi * kCarriers[k] * static_cast<double>(start + n) / kFs +
                          tones.ph[c][k]);
          x(n, c) = v;
          xs(n, c) = tones.at(c, start + n);
        }
      bank.push_frame(x, none, start);
      steady.push_frame(xs, none, start);
      if (!bank.window_full()) continue;
      const double centre = static_cast<double>(start + frame - L) + 0.5 * (L - 1);
      for (int c = 0; c < channels; ++c)
        for (int k = 0; k < 6; ++k) {
          const auto want = std::polar(amplitude(c, k, centre), tones.ph[c][k]);
          worst_fit = std::max(worst_fit, std::abs(bank.element_fit_phasor(c, k) - want));
          worst_plain = std::max(worst_plain, std::abs(bank.element_phasor(c, k) - want));
          worst_steady = std::max(worst_steady, std::abs(steady.element_fit_phasor(c, k) -
                                                         steady.element_phasor(c, k)));
        }
    }
    const double change = 0.2 * largest;                   // the largest change over a window
    EXPECT_GT(worst_plain, change / 100) << channels;      // the leakage is there
    EXPECT_LT(worst_fit, 1e-9 * largest) << channels;      // and gone: exact for linear trends
    EXPECT_LT(worst_steady, 1e-12 * largest) << channels;  // steady: the plain sums
  }
  // Without the option there is no fit.
  MatchedFilterBank plain(L, frame, kFs, kCarriers, 1, {});
  EXPECT_FALSE(plain.amplitude_slopes());
}

}  // namespace
}  // namespace metrack::dsp
