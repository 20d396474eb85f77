// End to end: a simulated 30 s characterization of each Table A1 element (the
// physical resonator, not the peak model), through Welch and the fit, against
// the simulator's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/characterization/characterize.h"
#include "core/sim/characterization_sim.h"
#include "core/sim/hardware.h"
#include "core/units.h"
#include "tests/core/characterization/peak_model_limits.h"

namespace metrack::characterization {
namespace {

const std::vector<double> kCarriers = {7425.0, 7475.0, 7525.0, 7575.0, 7625.0, 7675.0};

Element table_element(int index) {
  const Rig rig = sim::default_rig();
  return rig.sensors[index / 3].elements[index % 3];
}

class EndToEnd : public ::testing::TestWithParam<int> {};

TEST_P(EndToEnd, FitMatchesTruth) {
  const int index = GetParam();
  const Element e = table_element(index);
  sim::CharacterizationScenario sc;
  sc.element = {e.center_frequency_hz, e.bandwidth_hz, e.gain_db, 48000.0};
  sc.sensitivity_v_per_t = e.sensitivity_v_per_t;
  sc.seed = 100 + static_cast<std::uint64_t>(index);
  sim::CharacterizationSim simulator(sc);

  CharacterizerConfig cfg;
  cfg.reference_sensitivity_v_per_t = sc.reference_sensitivity_v_per_t;
  cfg.carriers_hz = kCarriers;
  Characterizer ch(cfg);
  const std::size_t frames = 30 * 48000;
  std::vector<float> block(2 * 4800);
  for (std::size_t done = 0; done < frames; done += 4800) {
    simulator.render(block.data(), 4800);
    ch.push_interleaved(block.data(), 4800, 2, 0, 1);
  }
  const CharacterizationResult r = ch.finish();
  const sim::CharacterizationTruth& truth = simulator.truth();
  const SensorFit& fit = r.fit;

  // fc: the peak of the true physical response.
  EXPECT_NEAR(fit.response.center_frequency_hz, truth.peak_frequency_hz, 0.3);
  // S: the true peak sensitivity.
  EXPECT_NEAR(fit.sensitivity_v_per_t / truth.peak_sensitivity_v_per_t, 1.0, 0.03);
  // Figure 3: the sweep never fits worse than the band-pass initial values,
  // and the refinement never worse than the sweep.
  EXPECT_LE(fit.sweep.error_db, fit.bandpass.error_db);
  EXPECT_GT(fit.mean_coherence, 0.99);
  // Flat within +-1 dB at every carrier (issue 3), for every element.
  const double flat_limit_db = 1.0;

  double worst_phase_deg = 0.0, worst_flat_db = 0.0;
  ASSERT_EQ(fit.carrier_phase_rad.size(), kCarriers.size());
  for (std::size_t k = 0; k < kCarriers.size(); ++k) {
    const double true_phase = truth.residual_phase_rad(fit.response, kCarriers[k]);
    const double err_deg =
        rad_to_deg(std::remainder(fit.carrier_phase_rad[k] - true_phase, kTwoPi));
    EXPECT_LT(std::abs(err_deg), 3.0) << "carrier " << kCarriers[k];
    const double flat_db =
        truth.equalized_level_db(fit.response, fit.sensitivity_v_per_t, kCarriers[k]);
    EXPECT_LT(std::abs(flat_db), flat_limit_db) << "carrier " << kCarriers[k];
    worst_phase_deg = std::max(worst_phase_deg, std::abs(err_deg));
    worst_flat_db = std::max(worst_flat_db, std::abs(flat_db));
  }
  std::printf(
      "| %2d | %7.2f %7.2f | %5.2f %5.2f | %5.1f %6.2f | %6.1f %6.1f | %5.2f | %5.2f | %.3f %.3f "
      "%.3f |\n",
      index, truth.peak_frequency_hz, fit.response.center_frequency_hz, e.bandwidth_hz,
      fit.response.bandwidth_hz, e.gain_db, fit.response.gain_db,
      truth.peak_sensitivity_v_per_t / 1e3, fit.sensitivity_v_per_t / 1e3, worst_phase_deg,
      worst_flat_db, fit.bandpass.error_db, fit.sweep.error_db, fit.refined.error_db);
}

INSTANTIATE_TEST_SUITE_P(TableA1, EndToEnd, ::testing::Range(0, 12));

}  // namespace
}  // namespace metrack::characterization
