// The sensor-model fit: the fast exhaustive sweep against a slow exact one,
// recovery of known models, carrier phases, and the limits of the peak model.
#include "core/characterization/sensor_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/dsp/resonator.h"
#include "core/dsp/sensor_model.h"
#include "core/error.h"
#include "core/sim/characterization_sim.h"
#include "core/sim/hardware.h"
#include "core/sim/random.h"
#include "core/units.h"
#include "tests/core/characterization/peak_model_limits.h"

namespace metrack::characterization {
namespace {

constexpr double kFs = 48000.0;
const std::vector<double> kCarriers = {7425.0, 7475.0, 7525.0, 7575.0, 7625.0, 7675.0};

dsp::SensorResponse table_response(int index) {
  const Element e = sim::default_rig().sensors[index / 3].elements[index % 3];
  return {e.center_frequency_hz, e.bandwidth_hz, e.gain_db, kFs};
}
double table_sensitivity(int index) {
  return sim::default_rig().sensors[index / 3].elements[index % 3].sensitivity_v_per_t;
}

// A transfer estimate on the 0.25 Hz grid from any complex response, with
// multiplicative noise of `noise` (relative) per bin.
template <typename Response>
TransferEstimate make_transfer(Response&& h, double noise, std::uint64_t seed) {
  sim::Rng rng(seed);
  TransferEstimate t;
  t.sample_rate_hz = kFs;
  t.bin_hz = 0.25;
  t.segments = 14;
  for (int k = 0; k <= 96000; ++k) {
    const double f = 0.25 * k;
    const std::complex<double> v = h(f) * (1.0 + noise * rng.normal());
    t.frequency_hz.push_back(f);
    t.h_v_per_t.push_back(v);
    t.asd_ratio_v_per_t.push_back(std::abs(v));
    t.coherence.push_back(1.0);
    t.asd_y_v_per_rthz.push_back(1e-6);
    t.asd_v_t_per_rthz.push_back(1e-7);
  }
  return t;
}

TransferEstimate physical_transfer(int index, double noise) {
  sim::CharacterizationScenario sc;
  sc.element = table_response(index);
  sc.sensitivity_v_per_t = table_sensitivity(index);
  const sim::CharacterizationSim simulator(sc);
  const sim::CharacterizationTruth truth = simulator.truth();
  return make_transfer([&](double f) { return truth.transfer_v_per_t(f); }, noise, 50 + index);
}

// ---- The slow reference: every candidate, double precision, std::log10 -----
// Written apart from the library's code. The closed form (DESIGN 3) is checked
// against dsp::sensor_model_magnitude below, so this is the exact sweep.
using test::reference_model_db;

struct RefBest {
  int i = 0, j = 0, k = 0;
  double cost = std::numeric_limits<double>::infinity();
};

RefBest reference_sweep(const MeasuredCurve& c, double fc0, double fb0, double g0) {
  const std::size_t n = c.frequency_hz.size();
  std::vector<double> cw(n), s2(n);
  for (std::size_t q = 0; q < n; ++q) {
    const double w = kTwoPi * c.frequency_hz[q] / kFs;
    cw[q] = std::cos(w);
    s2[q] = std::sin(w) * std::sin(w);
  }
  RefBest best;
  for (int i = -30; i <= 30; ++i) {
    const double cwc = std::cos(kTwoPi * (fc0 + i * 0.1) / kFs);
    for (int j = -60; j <= 60; ++j) {
      const double fb = fb0 + j * 0.1;
      if (fb <= 0.0) continue;
      const double beta = std::tan(kPi * fb / kFs);
      for (int k = 0; k < 16; ++k) {
        const double g = g0 - 15.0 + k;
        const double v2 = std::pow(10.0, -g / 10.0);
        double sum = 0.0;
        for (std::size_t q = 0; q < n; ++q) {
          const double d = cw[q] - cwc;
          const double b = beta * beta * s2[q];
          sum += std::abs(c.level_db[q] - (g + 10.0 * std::log10((d * d + v2 * b) / (d * d + b))));
        }
        const double cost = sum / static_cast<double>(n);
        if (cost < best.cost) best = {i, j, k, cost};
      }
    }
  }
  return best;
}

TEST(SweepReference, ClosedFormIsTheSensorModel) {
  sim::Rng rng(1);
  for (int n = 0; n < 200; ++n) {
    const double fc = rng.uniform(7400, 7750), fb = rng.uniform(1, 30), g = rng.uniform(-70, -10);
    const double f = rng.uniform(7300, 7800);
    const double api = 20.0 * std::log10(dsp::sensor_model_magnitude({fc, fb, g, kFs}, f));
    EXPECT_NEAR(reference_model_db(f, fc, fb, g), api, 1e-9);
  }
}

// The fast sweep returns exactly the slow exhaustive sweep's optimum.
void expect_sweep_equals_reference(int element, std::size_t decimate) {
  const TransferEstimate t = physical_transfer(element, 0.01);
  const SensorFit fit = fit_sensor(t, FitConfig{}, kCarriers);
  MeasuredCurve curve;  // optionally every decimate-th bin, to keep the reference quick
  curve.sample_rate_hz = kFs;
  for (std::size_t q = 0; q < fit.measured.frequency_hz.size(); q += decimate) {
    curve.frequency_hz.push_back(fit.measured.frequency_hz[q]);
    curve.level_db.push_back(fit.measured.level_db[q]);
  }
  const double fc0 = fit.bandpass.response.center_frequency_hz;
  const double fb0 = fit.bandpass.response.bandwidth_hz;
  const double g0 = fit.bandpass.response.gain_db;
  SweepGrid grid;
  grid.center_frequency_hz = fc0;
  grid.bandwidth_hz = fb0;
  grid.gain_db = g0;
  const SweepResult fast = exhaustive_sweep(curve, grid);
  const RefBest ref = reference_sweep(curve, fc0, fb0, g0);
  EXPECT_EQ(fast.candidates, 61u * 121u * 16u);
  EXPECT_DOUBLE_EQ(fast.best.center_frequency_hz, fc0 + ref.i * 0.1);
  EXPECT_DOUBLE_EQ(fast.best.bandwidth_hz, fb0 + ref.j * 0.1);
  EXPECT_DOUBLE_EQ(fast.best.gain_db, g0 - 15.0 + ref.k);
  EXPECT_NEAR(fast.cost_db, ref.cost, 1e-12);
  EXPECT_GE(fast.rechecked, 1u);
}

TEST(ExhaustiveSweep, EqualsExactSweepS0XFullResolution) {
  expect_sweep_equals_reference(0, 1);
}
TEST(ExhaustiveSweep, EqualsExactSweepS1Z) {
  expect_sweep_equals_reference(5, 4);
}
TEST(ExhaustiveSweep, EqualsExactSweepS2Z) {
  expect_sweep_equals_reference(8, 4);
}
TEST(ExhaustiveSweep, EqualsExactSweepS3Z) {
  expect_sweep_equals_reference(11, 4);
}

TEST(ExhaustiveSweep, PaperGridHas118096Candidates) {
  SweepGrid g;
  g.center_frequency_hz = 7500.0;
  g.bandwidth_hz = 9.0;
  g.gain_db = -30.0;
  EXPECT_EQ(g.fc_steps(), 30);
  EXPECT_EQ(g.fb_steps(), 60);
  EXPECT_EQ(g.gain_count(), 16);
  // A narrow initial width: the non-positive widths of the grid are skipped.
  MeasuredCurve c;
  c.sample_rate_hz = kFs;
  for (double f = 7400.0; f <= 7700.0; f += 1.0) {
    c.frequency_hz.push_back(f);
    c.level_db.push_back(20.0 * std::log10(dsp::sensor_model_magnitude({7500, 9, -30, kFs}, f)));
  }
  EXPECT_EQ(exhaustive_sweep(c, g).candidates, 118096u);
  g.bandwidth_hz = 4.0;  // widths -2.0 .. 10.0: the 21 from -2.0 to 0.0 are skipped
  EXPECT_EQ(exhaustive_sweep(c, g).candidates, 61u * 100u * 16u);
}

TEST(SensorFit, RecoversAPeakModelSensorExactly) {
  // A sensor that IS the peak model, noise-free: the sweep and refinement find
  // it, S is its sensitivity, and its own equalizer leaves zero phase.
  const dsp::SensorResponse truth{7531.3, 11.7, -40.6, kFs};
  const double s = 95e3;
  const dsp::BiquadCoefficients model = dsp::sensor_model(truth);
  const TransferEstimate t =
      make_transfer([&](double f) { return s * model.response(kTwoPi * f / kFs); }, 0.0, 1);
  const SensorFit fit = fit_sensor(t, FitConfig{}, kCarriers);
  EXPECT_NEAR(fit.response.center_frequency_hz, truth.center_frequency_hz, 0.01);
  EXPECT_NEAR(fit.response.bandwidth_hz, truth.bandwidth_hz, 0.01);
  EXPECT_NEAR(fit.response.gain_db, truth.gain_db, 0.01);
  EXPECT_NEAR(fit.sensitivity_v_per_t / s, 1.0, 1e-4);
  EXPECT_LT(fit.refined.error_db, 1e-3);
  EXPECT_LE(fit.sweep.error_db, fit.bandpass.error_db);
  EXPECT_TRUE(fit.warnings.empty()) << fit.warnings.front();
  for (std::size_t k = 0; k < kCarriers.size(); ++k) {
    EXPECT_NEAR(fit.carrier_phase_rad[k], 0.0, deg_to_rad(0.05));
    EXPECT_NEAR(fit.carrier_residual_db[k], 0.0, 0.01);
  }
}

TEST(SensorFit, CarrierPhaseIsTheChannelDelay) {
  // Peak-model sensor behind a 20 us delay: after its equalizer the residual
  // phase at each carrier is -2 pi f tau, also for a carrier between bins.
  const dsp::SensorResponse truth{7600.0, 10.0, -45.0, kFs};
  const dsp::BiquadCoefficients model = dsp::sensor_model(truth);
  const double tau = 20e-6;
  const TransferEstimate t = make_transfer(
      [&](double f) {
        return 1e5 * model.response(kTwoPi * f / kFs) * std::polar(1.0, -kTwoPi * f * tau);
      },
      0.0, 1);
  const std::vector<double> carriers = {7425.0, 7550.1, 7675.0};
  const SensorFit fit = fit_sensor(t, FitConfig{}, carriers);
  for (std::size_t k = 0; k < carriers.size(); ++k)
    EXPECT_NEAR(std::remainder(fit.carrier_phase_rad[k] + kTwoPi * carriers[k] * tau, kTwoPi), 0.0,
                deg_to_rad(0.05))
        << carriers[k];
}

TEST(SensorFit, SweepBeatsBandpassOnEveryElement) {
  // Figure 3's point, on the physical response of every Table A1 element.
  for (int e = 0; e < 12; ++e) {
    const SensorFit fit = fit_sensor(physical_transfer(e, 0.005), FitConfig{}, kCarriers);
    EXPECT_LE(fit.sweep.error_db, fit.bandpass.error_db) << e;
  }
}

TEST(SensorFit, WarnsWhereThePeakModelCannotFollow) {
  // A response no peak model follows: the physical resonator of S0-X with a
  // second resonance 120 Hz above it (a loose cantilever mode).
  const dsp::SensorResponse main{7485.8, 8.8, -40.0, kFs}, spur{7605.0, 6.0, -46.0, kFs};
  const dsp::SectionPair a = dsp::mechanical_resonator(main), b = dsp::mechanical_resonator(spur);
  const TransferEstimate t = make_transfer(
      [&](double f) {
        const double w = kTwoPi * f / kFs;
        return 1e5 * (a.response(w) + 0.5 * b.response(w));
      },
      0.0, 1);
  const SensorFit fit = fit_sensor(t, FitConfig{}, kCarriers);
  bool poor = false, off_flat = false;
  for (const std::string& w : fit.warnings) {
    poor = poor || w.find("fits poorly") != std::string::npos;
    off_flat = off_flat || w.find("off flat") != std::string::npos;
  }
  EXPECT_TRUE(poor);
  EXPECT_TRUE(off_flat);
}

TEST(SensorFit, FreeRefinementNeverWorseThanSweep) {
  FitConfig c;
  c.pin_center = false;
  for (int e : {0, 4, 8}) {
    const SensorFit fit = fit_sensor(physical_transfer(e, 0.005), c, kCarriers);
    EXPECT_LE(fit.refined.error_db, fit.sweep.error_db + 1e-12) << e;
  }
}

TEST(PeakModelLimits, EveryTableA1ElementCanBeFlattenedAtAllCarriers) {
  // The physical resonator's skirts are tilted (dsp/resonator.h) where the
  // peak model's are symmetric, most for the resonances at the low end of the
  // carrier range (S0-X, S0-Y, S0-Z, carriers up to 190 Hz above them). Some
  // peak model must still make every element flat within +-1 dB at all six
  // carriers, or issue 3's flatness requirement could not be met by any fit.
  for (int e = 0; e < 12; ++e)
    EXPECT_LT(test::best_possible_flatness_db(table_response(e), table_sensitivity(e), kCarriers),
              0.75)
        << e;
}

TEST(SensorFit, TooFewSegmentsThrows) {
  TransferEstimate t = physical_transfer(0, 0.0);
  t.segments = 3;
  try {
    fit_sensor(t, FitConfig{}, kCarriers);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("too short"), std::string::npos) << e.what();
    // The resolution as a person writes it (the transfer's 0.25 Hz bins).
    EXPECT_NE(std::string(e.what()).find("(0.25 Hz bins)"), std::string::npos) << e.what();
  }
}

TEST(SensorFit, NoResonanceThrows) {
  // Flat sensor.
  const TransferEstimate flat = make_transfer([](double) { return 1e4; }, 0.01, 3);
  try {
    fit_sensor(flat, FitConfig{}, kCarriers);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no resonance inside 7300.0 Hz to 7900.0 Hz"),
              std::string::npos)
        << e.what();
  }
  // Resonance at 8.2 kHz.
  const dsp::BiquadCoefficients high = dsp::sensor_model({8200.0, 10.0, -40.0, kFs});
  const TransferEstimate t =
      make_transfer([&](double f) { return 1e5 * high.response(kTwoPi * f / kFs); }, 0.0, 1);
  try {
    fit_sensor(t, FitConfig{}, kCarriers);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("peaks at 8200.0 Hz"), std::string::npos) << e.what();
  }
}

// Too few bins around the peak for the level: the message says where it
// looked, how far apart the bins are and what to change.
TEST(SensorFit, NoBinsForTheLevelSaysWhatToChange) {
  const TransferEstimate t = physical_transfer(0, 0.0);
  FitConfig config;
  config.level_half_width_bandwidths = 1e-6;  // +-9 uHz: between two 0.25 Hz bins
  try {
    fit_sensor(t, config, kCarriers);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no bins to fit the sensitivity level within +-"), std::string::npos) << m;
    EXPECT_NE(m.find("the spectra's bins are 0.25 Hz apart"), std::string::npos) << m;
    EXPECT_NE(m.find("use a longer Welch segment"), std::string::npos) << m;
    EXPECT_NE(m.find("raise the Helmholtz noise level"), std::string::npos) << m;
  }
}

TEST(SensorFit, SilentReferenceInBandThrows) {
  TransferEstimate t = physical_transfer(0, 0.0);
  for (double& a : t.asd_v_t_per_rthz) a = 0.0;
  try {
    fit_sensor(t, FitConfig{}, kCarriers);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("reference channel is silent"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace metrack::characterization
