#pragma once
// Test helpers, written apart from the library: the peak model's level in
// closed form (DESIGN 3) and the best flatness any peak model can reach.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/dsp/sensor_model.h"
#include "core/sim/characterization_sim.h"
#include "core/units.h"

namespace metrack::test {

// 20 log10 |H_s(f)| for H_s = 10^(G/20) P(fc, fb, -G) at 48 kHz.
inline double reference_model_db(double f, double fc, double fb, double g_db) {
  constexpr double fs = 48000.0;
  const double w = kTwoPi * f / fs, wc = kTwoPi * fc / fs;
  const double delta = std::cos(w) - std::cos(wc);
  const double beta = std::tan(kPi * fb / fs);
  const double s2 = beta * beta * std::sin(w) * std::sin(w);
  const double v0 = std::pow(10.0, -g_db / 20.0);
  return g_db + 10.0 * std::log10((delta * delta + v0 * v0 * s2) / (delta * delta + s2));
}

// Best possible max |dB error| at the carriers of any peak model with fc within
// 0.3 Hz of the true physical peak and S within 3 % of the true peak level
// (the end-to-end tolerances): brute force over fb (0.2 Hz) and G (0.5 dB).
inline double best_possible_flatness_db(const dsp::SensorResponse& element,
                                        double sensitivity_v_per_t,
                                        const std::vector<double>& carriers_hz) {
  sim::CharacterizationScenario sc;
  sc.element = element;
  sc.sensitivity_v_per_t = sensitivity_v_per_t;
  const sim::CharacterizationSim simulator(sc);
  const sim::CharacterizationTruth& truth = simulator.truth();
  std::vector<double> target;
  for (const double f : carriers_hz)
    target.push_back(
        20.0 * std::log10(std::abs(truth.transfer_v_per_t(f)) / truth.peak_sensitivity_v_per_t));
  const double s_tol_db = 20.0 * std::log10(1.03);
  double best = std::numeric_limits<double>::infinity();
  for (double dfc = -0.3; dfc <= 0.3001; dfc += 0.15)
    for (double fb = 2.0; fb <= 40.0; fb += 0.2)
      for (double g = -90.0; g <= -15.0; g += 0.5) {
        double lo = 1e9, hi = -1e9;
        for (std::size_t k = 0; k < carriers_hz.size(); ++k) {
          const double r =
              target[k] - reference_model_db(carriers_hz[k], truth.peak_frequency_hz + dfc, fb, g);
          lo = std::min(lo, r);
          hi = std::max(hi, r);
        }
        const double offset = std::clamp(0.5 * (lo + hi), -s_tol_db, s_tol_db);
        best = std::min(best, std::max(hi - offset, offset - lo));
      }
  return best;
}

}  // namespace metrack::test
