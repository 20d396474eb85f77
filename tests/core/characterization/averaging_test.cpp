// The random error of the averaged transfer function (core/characterization/
// averaging.h) against its closed form, against the scatter of H1 measured
// over many independent realizations of a known linear system, and on the
// simulated Helmholtz bench.
#include "core/characterization/averaging.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/characterization/characterize.h"
#include "core/error.h"
#include "core/sim/characterization_sim.h"

namespace metrack::characterization {
namespace {

TEST(TransferRandomError, ClosedForm) {
  EXPECT_DOUBLE_EQ(transfer_random_error(0.5, 10), std::sqrt(0.5 / (2.0 * 10 * 0.5)));
  EXPECT_DOUBLE_EQ(transfer_random_error(1.0, 3), 0.0);
  EXPECT_EQ(transfer_random_error(0.0, 100), std::numeric_limits<double>::infinity());
  EXPECT_EQ(transfer_random_error(0.9, 0), std::numeric_limits<double>::infinity());
  // 1/sqrt(n): four times the averages halve the error.
  EXPECT_NEAR(transfer_random_error(0.8, 400) / transfer_random_error(0.8, 100), 0.5, 1e-12);
}

// y = v + e with white v and e of equal power: coherence 1/2 at every bin.
// The relative scatter of |H1| over bins and realizations must match eps
// (Bendat & Piersol's first-order result; 64 independent segments, no
// overlap, so that n counts independent averages exactly).
TEST(TransferRandomError, MatchesTheScatterOfH1OverRealizations) {
  dsp::WelchConfig config;
  config.sample_rate_hz = 48000.0;
  config.segment_s = 256.0 / 48000.0;
  config.overlap = 0.0;
  constexpr std::size_t kSegments = 64, kLength = 256 * kSegments;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss;
  double sum = 0.0, sum_sq = 0.0, sum_coherence = 0.0;
  std::size_t count = 0;
  for (int run = 0; run < 40; ++run) {
    dsp::Welch welch(config, 2);
    std::vector<double> y(kLength), v(kLength);
    for (std::size_t i = 0; i < kLength; ++i) {
      v[i] = gauss(rng);
      y[i] = v[i] + gauss(rng);
    }
    welch.push(y, v);
    const dsp::TransferEstimate t = dsp::transfer_function(welch.spectra(), 1.0);
    ASSERT_EQ(t.segments, kSegments);
    for (std::size_t k = 5; k + 5 < t.frequency_hz.size(); ++k) {  // away from DC and Nyquist
      const double m = std::abs(t.h_v_per_t[k]);
      sum += m;
      sum_sq += m * m;
      sum_coherence += t.coherence[k];
      ++count;
    }
  }
  const double mean = sum / count;
  const double relative_sd = std::sqrt(sum_sq / count - mean * mean) / mean;
  const double predicted = transfer_random_error(0.5, kSegments);  // 0.0884
  EXPECT_NEAR(mean, 1.0, 0.01);
  EXPECT_NEAR(sum_coherence / count, 0.5, 0.03);
  EXPECT_NEAR(relative_sd / predicted, 1.0, 0.1) << relative_sd << " vs " << predicted;
}

// The simulated bench (Table A1's S0-X, 5 uT rms): too short a sweep is not
// ready, a sweep long enough is, and the resonance the progress reports is
// the element's peak.
TEST(AveragingProgress, OnTheSimulatedBenchBecomesReady) {
  sim::CharacterizationScenario scenario;
  sim::CharacterizationSim bench(scenario);
  CharacterizerConfig config;
  config.reference_sensitivity_v_per_t = scenario.reference_sensitivity_v_per_t;
  config.welch.segment_s = 1.0;
  Characterizer characterizer(config);
  std::vector<float> block(2 * 4800);
  const auto run_s = [&](double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 10); ++i) {
      bench.render(block.data(), 4800);
      characterizer.push_interleaved(block.data(), 4800, 2, 0, 1);
    }
  };
  run_s(1.5);
  const AveragingProgress early = averaging_progress(characterizer.transfer());
  EXPECT_EQ(early.averages, 2u);
  EXPECT_FALSE(early.ready);
  run_s(28.5);
  const AveragingProgress late = averaging_progress(characterizer.transfer());
  EXPECT_EQ(late.averages, 59u);  // 30 s of 1 s segments, half overlapping
  EXPECT_LT(late.worst_error, early.worst_error);
  EXPECT_TRUE(late.ready) << late.worst_error << " at " << late.worst_error_hz;
  EXPECT_NEAR(late.resonance_hz, bench.truth().peak_frequency_hz, 1.0);
  // The field is ~80 dB above the noise floors, so the coherence is limited by
  // the 1 Hz resolution across a resonance 8.8 Hz wide (bias), not by noise.
  EXPECT_GT(late.coherence_at_resonance, 0.95);
  EXPECT_LE(late.min_coherence, late.mean_coherence);
  EXPECT_THROW(averaging_progress(characterizer.transfer(), 30000.0, 31000.0), Error);
}

}  // namespace
}  // namespace metrack::characterization
