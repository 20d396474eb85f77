// An engine that runs for days (issue 14): the sample counters and carrier
// phases must not lose precision. The simulator and the pipeline start 10
// days in (sample 41 472 000 000) and are held against the same run started
// at sample 0: the coil-current phasors of a steady carrier are the same to
// 1e-9 (a phase drifting by round-off would show at once), the time stamps are
// the sample index over 48 kHz to a microsecond's fraction, and the distances
// are as close to the simulator's truth as on day one.
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "core/frame_time.h"
#include "core/pipeline.h"
#include "core/sim/simulator.h"
#include "tests/support/sim_fixture.h"

namespace metrack {
namespace {

struct RunFigures {
  std::vector<std::complex<double>> first_currents;  // of the first full window
  double max_current_change = 0.0;                   // |I(f) - I(first)| / |I| over the run
  double max_time_error_s = 0.0;                     // time_s against end / fs
  double mae_m = 0.0;                                // mean |d - truth| over pairs and frames
};

RunFigures run_from(SampleIndex start) {
  sim::SimulationConfig c = test::sim_config(sim::Scenario::kGait, "none");
  c.start_sample = start;
  sim::Simulator simulator(c);
  PipelineOptions o = test::options_for(simulator);
  o.first_sample = start;
  FramePipeline pipeline(simulator.rig(), o);
  const Rig& rig = simulator.rig();
  RunFigures run;
  double error_sum = 0.0;
  long count = 0;
  test::run_sim(simulator, pipeline, 470, [&](const FrameResult& r) {  // 5 s
    if (!r.window_full) return;
    const double exact_s =
        (static_cast<double>(r.end) - 0.5 * (rig.matched_filter_length + 1)) / rig.sample_rate_hz;
    run.max_time_error_s = std::max(run.max_time_error_s, std::abs(r.time_s - exact_s));
    if (run.first_currents.empty()) run.first_currents = r.coil_current_a;
    for (std::size_t j = 0; j < r.coil_current_a.size(); ++j)
      run.max_current_change =
          std::max(run.max_current_change, std::abs(r.coil_current_a[j] - run.first_currents[j]) /
                                               std::abs(run.first_currents[j]));
    const int sensors = static_cast<int>(rig.sensors.size());
    for (std::size_t p = 0; p < r.pairs.size(); ++p) {
      if (!r.pairs[p].valid) continue;
      const double truth = simulator.true_distance_m(static_cast<int>(p) / sensors,
                                                     static_cast<int>(p) % sensors, r.time_s);
      if (truth > 0.6) continue;
      error_sum += std::abs(r.pairs[p].distance_m - truth);
      ++count;
    }
  });
  EXPECT_GT(count, 3000);
  run.mae_m = error_sum / static_cast<double>(count);
  return run;
}

TEST(LongRun, TenDaysInTheCountersPhasesAndDistancesAreAsOnDayOne) {
  constexpr SampleIndex kTenDays = SampleIndex{10} * 86400 * 48000;
  static_assert(kTenDays % 512 == 0, "on the frame grid");
  const RunFigures day0 = run_from(0);
  const RunFigures day10 = run_from(kTenDays);
  ASSERT_EQ(day0.first_currents.size(), day10.first_currents.size());
  // A steady carrier's phasor is the same whenever it is measured: the phase
  // reference is the global sample index, reduced exactly.
  for (std::size_t j = 0; j < day0.first_currents.size(); ++j)
    EXPECT_LT(std::abs(day10.first_currents[j] - day0.first_currents[j]) /
                  std::abs(day0.first_currents[j]),
              1e-9)
        << "coil " << j;
  EXPECT_LT(day10.max_current_change, 1e-9);
  EXPECT_LT(day0.max_current_change, 1e-9);
  // 864 000 s in a double: a resolution of ~1e-10 s, far below a sample.
  EXPECT_LT(day10.max_time_error_s, 1e-9);
  // Another stretch of the same gait: as accurate as on day one (ideal
  // hardware: the paper's estimator within ~0.1 cm).
  std::printf(
      "day 0: MAE %.4f cm; day 10: MAE %.4f cm, phasor offset %.2e, time error %.1e s\n",
      100 * day0.mae_m, 100 * day10.mae_m,
      std::abs(day10.first_currents[0] - day0.first_currents[0]) / std::abs(day0.first_currents[0]),
      day10.max_time_error_s);
  EXPECT_LT(day0.mae_m, 2e-3);
  EXPECT_LT(day10.mae_m, 1.25 * day0.mae_m + 1e-4)
      << "day 0 " << day0.mae_m << " m, day 10 " << day10.mae_m << " m";
}

}  // namespace
}  // namespace metrack
