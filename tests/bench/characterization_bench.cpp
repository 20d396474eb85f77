// Characterization fit speed (brief: the exhaustive sweep of 118,096 candidates
// over ~1200 bins <= 100 ms on one core; all 12 Table A1 elements <= 1 s on 2
// cores). The measured curves are built from each element's true physical
// response with a little deterministic noise, so the benchmark measures the
// fit alone, not the simulation.
#include <benchmark/benchmark.h>

#include <cmath>
#include <thread>
#include <vector>

#include "core/characterization/sensor_fit.h"
#include "core/sim/characterization_sim.h"
#include "core/sim/hardware.h"
#include "core/sim/random.h"

namespace {

using namespace metrack;
using namespace metrack::characterization;

const std::vector<double> kCarriers = {7425.0, 7475.0, 7525.0, 7575.0, 7625.0, 7675.0};

TransferEstimate synthetic_transfer(int index) {
  const Element e = sim::default_rig().sensors[index / 3].elements[index % 3];
  sim::CharacterizationScenario sc;
  sc.element = {e.center_frequency_hz, e.bandwidth_hz, e.gain_db, 48000.0};
  sc.sensitivity_v_per_t = e.sensitivity_v_per_t;
  const sim::CharacterizationSim simulator(sc);
  sim::Rng rng(7 + index);
  TransferEstimate t;
  t.sample_rate_hz = 48000.0;
  t.bin_hz = 0.25;
  t.segments = 14;
  for (int k = 0; k <= 96000; ++k) {
    const double f = 0.25 * k;
    const std::complex<double> h =
        simulator.truth().transfer_v_per_t(f) * (1.0 + 0.005 * rng.normal());
    t.frequency_hz.push_back(f);
    t.h_v_per_t.push_back(h);
    t.asd_ratio_v_per_t.push_back(std::abs(h));
    t.coherence.push_back(1.0);
    t.asd_y_v_per_rthz.push_back(1e-6);
    t.asd_v_t_per_rthz.push_back(1e-7);
  }
  return t;
}

void BM_ExhaustiveSweepOneElement(benchmark::State& state) {
  const TransferEstimate t = synthetic_transfer(0);
  const SensorFit fit = fit_sensor(t, FitConfig{}, kCarriers);
  SweepGrid grid;
  grid.center_frequency_hz = fit.bandpass.response.center_frequency_hz;
  grid.bandwidth_hz = fit.bandpass.response.bandwidth_hz;
  grid.gain_db = fit.bandpass.response.gain_db;
  SweepResult r;
  for (auto _ : state) {
    r = exhaustive_sweep(fit.measured, grid);
    benchmark::DoNotOptimize(r);
  }
  state.counters["candidates"] = static_cast<double>(r.candidates);
  state.counters["bins"] = static_cast<double>(fit.measured.level_db.size());
  state.counters["rechecked"] = static_cast<double>(r.rechecked);
}
BENCHMARK(BM_ExhaustiveSweepOneElement)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FitSensorOneElement(benchmark::State& state) {
  const TransferEstimate t = synthetic_transfer(0);
  for (auto _ : state) benchmark::DoNotOptimize(fit_sensor(t, FitConfig{}, kCarriers));
}
BENCHMARK(BM_FitSensorOneElement)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole fit (band-pass, sweep, refinement, level, carrier phases) for all
// 12 elements, split over two threads (core has no threads; the caller does).
void BM_FitAllTwelveTwoThreads(benchmark::State& state) {
  std::vector<TransferEstimate> transfers;
  for (int i = 0; i < 12; ++i) transfers.push_back(synthetic_transfer(i));
  std::vector<SensorFit> fits(12);
  for (auto _ : state) {
    std::vector<std::thread> workers;
    for (int w = 0; w < 2; ++w)
      workers.emplace_back([&, w] {
        for (int i = w; i < 12; i += 2) fits[i] = fit_sensor(transfers[i], FitConfig{}, kCarriers);
      });
    for (auto& t : workers) t.join();
    benchmark::DoNotOptimize(fits);
  }
}
BENCHMARK(BM_FitAllTwelveTwoThreads)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
