#include "core/dsp/peak_filter.h"

#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "core/dsp/resonator.h"
#include "core/dsp/biquad.h"
#include "core/dsp/sensor_model.h"
#include "core/sim/hardware.h"
#include "core/units.h"
#include "tests/support/tolerances.h"

namespace metrack::dsp {
namespace {

constexpr double kFs = 48000.0;

// Response of a biquad measured by running it: steady-state amplitude of a
// sinusoid, from the recursion itself rather than from the coefficients.
double measured_gain(const BiquadCoefficients& c, double f_hz) {
  BiquadState s;
  const double w = kTwoPi * f_hz / kFs;
  const int settle = 200000, n = 96000;  // narrow resonances ring for ~0.1 s
  std::complex<double> acc = 0;
  for (int i = 0; i < settle + n; ++i) {
    const double y = s.process(c, std::cos(w * i));
    if (i >= settle) acc += y * std::polar(1.0, -w * i);
  }
  return 2.0 * std::abs(acc) / n;
}

TEST(PeakFilter, ClosedFormEqualsBiquadResponse) {
  for (double g : {-45.0, -12.0, 6.0, 40.0}) {
    for (double fb : {8.2, 19.0, 300.0}) {
      const PeakFilterParams p{7500.0, fb, g, kFs};
      const BiquadCoefficients c = peak_filter(p);
      for (double f = 6000.0; f <= 9000.0; f += 7.3) {
        const double biquad = std::abs(c.response(kTwoPi * f / kFs));
        const double closed = peak_filter_magnitude(p, f);
        EXPECT_NEAR(closed / biquad, 1.0, test::kClosedFormVsBiquad) << g << " " << fb << " " << f;
      }
    }
  }
}

TEST(PeakFilter, BoostHasGainAtCenterAndUnityFarAway) {
  const PeakFilterParams p{7500.0, 10.0, 40.0, kFs};
  EXPECT_NEAR(peak_filter_magnitude(p, 7500.0), 100.0, 1e-9);
  EXPECT_NEAR(std::abs(peak_filter(p).response(0.0)), 1.0, 1e-12);
  // -3 dB points of the boost: the gain is sqrt((V0^2+1)/2) at fc +- fb/2 for
  // Zoelzer's bandwidth definition (approximately, narrow band).
  const double edge = peak_filter_magnitude(p, 7505.0);
  EXPECT_NEAR(edge, std::sqrt((100.0 * 100.0 + 1.0) / 2.0), 0.5);
}

TEST(PeakFilter, RecursionMatchesResponse) {
  const BiquadCoefficients c = peak_filter({7500.0, 10.0, 40.0, kFs});
  for (double f : {7300.0, 7495.0, 7500.0, 7650.0})
    EXPECT_NEAR(measured_gain(c, f) / std::abs(c.response(kTwoPi * f / kFs)), 1.0, 1e-6) << f;
}

TEST(PeakFilter, BoostTimesCutIsIdentity) {
  for (double g : {3.0, 20.0, 53.0}) {
    const BiquadCoefficients boost = peak_filter({7600.0, 9.0, g, kFs});
    const BiquadCoefficients cut = peak_filter({7600.0, 9.0, -g, kFs});
    for (double f = 100.0; f < 23900.0; f += 97.0) {
      const double w = kTwoPi * f / kFs;
      EXPECT_NEAR(std::abs(boost.response(w) * cut.response(w) - 1.0), 0.0, test::kRoundOff);
    }
    // In the time domain too: the cascade passes an impulse unchanged.
    BiquadState a, b;
    for (int n = 0; n < 5000; ++n) {
      const double x = n == 0 ? 1.0 : 0.0;
      EXPECT_NEAR(b.process(cut, a.process(boost, x)), x, 1e-9);
    }
  }
}

TEST(SensorModel, ZeroDbAtResonanceAndGainFarAway) {
  const SensorResponse s{7485.8, 8.8, -40.0, kFs};
  EXPECT_NEAR(sensor_model_magnitude(s, 7485.8), 1.0, 1e-9);
  // Far from a 8.8 Hz wide resonance (near DC) the level is G.
  EXPECT_NEAR(amplitude_to_db(sensor_model_magnitude(s, 100.0)), -40.0, 0.01);
  const double w = kTwoPi * 7485.8 / kFs;
  EXPECT_NEAR(std::abs(sensor_model(s).response(w)), 1.0, 1e-9);
}

TEST(SensorModel, EqualizerTimesSensorIsFlatWithin001DbOverTheBand) {
  const Rig rig = sim::default_rig();
  for (const auto& node : rig.sensors)
    for (const auto& e : node.elements) {
      const SensorResponse s = SensorResponse::of(e, kFs);
      const BiquadCoefficients model = sensor_model(s), eq = equalizer(s);
      for (double f = 7400.0; f <= 7700.0; f += 0.5) {
        const double w = kTwoPi * f / kFs;
        const double db = amplitude_to_db(std::abs(model.response(w) * eq.response(w)));
        ASSERT_LT(std::abs(db), 0.01) << node.name << e.axis << " at " << f;
      }
    }
}

TEST(MechanicalResonator, PhaseNearMinus90AtResonanceAndMagnitudeNearPeakModel) {
  const SensorResponse s{7485.8, 8.8, -40.0, kFs};
  const SectionPair m = mechanical_resonator(s);
  const double w0 = kTwoPi * s.center_frequency_hz / kFs;
  // R(j w0) = 1 - j eps and A(j w0) = -j: H = g (V0 - j (V0 - 1) eps) (-j), V0 = 100.
  const std::complex<double> expected =
      0.01 * std::complex<double>(100.0, -99.0 * kDisplacementShare) * std::complex<double>(0, -1);
  EXPECT_NEAR(std::abs(m.response(w0) - expected), 0.0, 1e-9);
  EXPECT_NEAR(std::arg(m.response(w0)),
              std::atan2(-99.0 * kDisplacementShare, 100.0) - kPi / 2, 1e-9);
  // -3 dB width of the digital resonance is fb (prewarped).
  const double peak = std::abs(m.response(w0));
  const double lo = std::abs(m.response(kTwoPi * (s.center_frequency_hz - 4.4) / kFs));
  const double hi = std::abs(m.response(kTwoPi * (s.center_frequency_hz + 4.4) / kFs));
  EXPECT_NEAR(amplitude_to_db(lo / peak), -3.0, 0.15);
  EXPECT_NEAR(amplitude_to_db(hi / peak), -3.0, 0.15);
  // Close to the peak model in magnitude over the carriers' band, but with
  // tilted skirts (more than the peak model below resonance, less above).
  for (double df = -100.0; df <= 200.0; df += 5.0) {  // the carriers lie in -61..+189 Hz
    const double f = s.center_frequency_hz + df;
    const double ratio_db =
        amplitude_to_db(std::abs(m.response(kTwoPi * f / kFs)) / sensor_model_magnitude(s, f));
    ASSERT_LT(std::abs(ratio_db), 1.0) << df;
  }
  const auto ratio_at = [&](double df) {
    const double f = s.center_frequency_hz + df;
    return std::abs(m.response(kTwoPi * f / kFs)) / sensor_model_magnitude(s, f);
  };
  EXPECT_GT(ratio_at(-150.0), 1.0);
  EXPECT_LT(ratio_at(150.0), 1.0);
}

}  // namespace
}  // namespace metrack::dsp
