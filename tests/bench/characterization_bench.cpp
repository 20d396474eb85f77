// Characterization fit speed (brief: the exhaustive sweep of 118,096 candidates
// over ~1200 bins <= 100 ms on one core; all 12 Table A1 elements <= 1 s on 2
// cores). The measured curves are built from each element's true physical
// response with a little deterministic noise, so the benchmark measures the
// fit alone, not the simulation.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "core/characterization/averaging.h"
#include "core/characterization/characterize.h"
#include "core/characterization/sensor_fit.h"
#include "core/characterization/workbench_view.h"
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

// The workbench's live update (issue 10): after 30 s of a simulated sweep
// (all 14 averaged 4 s segments), one snapshot of the averages (the transfer
// function of 96,001 bins), its averaging progress and the curves of the two
// plotted bands - what the bench's worker and the GUI do about 3 times a
// second. The sweep is simulated once, outside the timing.
class LiveSweep : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State&) override {
    if (characterizer_) return;
    sim::CharacterizationSim bench{sim::table_a1_scenario("S1-Y")};
    CharacterizerConfig config;
    config.reference_sensitivity_v_per_t = bench.scenario().reference_sensitivity_v_per_t;
    characterizer_ = std::make_unique<Characterizer>(config);
    std::vector<float> block(2 * 4800);
    for (int i = 0; i < 300; ++i) {
      bench.render(block.data(), 4800);
      characterizer_->push_interleaved(block.data(), 4800, 2, 0, 1);
    }
  }
  static std::unique_ptr<Characterizer> characterizer_;
};
std::unique_ptr<Characterizer> LiveSweep::characterizer_;

BENCHMARK_DEFINE_F(LiveSweep, BM_LiveTransferUpdate)(benchmark::State& state) {
  for (auto _ : state) {
    const CharacterizationSnapshot snap = characterizer_->snapshot();
    const AveragingProgress p = averaging_progress(snap.transfer);
    const TransferCurves asd = transfer_curves(snap.transfer, 6500.0, 8500.0, 3000, 2e4);
    const TransferCurves h = transfer_curves(snap.transfer, 7300.0, 7900.0);
    benchmark::DoNotOptimize(p);
    benchmark::DoNotOptimize(asd);
    benchmark::DoNotOptimize(h);
  }
  state.counters["segments"] = static_cast<double>(characterizer_->segments());
}
BENCHMARK_REGISTER_F(LiveSweep, BM_LiveTransferUpdate)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Stop & fit of that sweep: the checks and the whole fit of one element.
BENCHMARK_DEFINE_F(LiveSweep, BM_StopAndFitOneElement)(benchmark::State& state) {
  const CharacterizationSnapshot snap = characterizer_->snapshot();
  for (auto _ : state) benchmark::DoNotOptimize(characterize(snap, characterizer_->config()));
}
BENCHMARK_REGISTER_F(LiveSweep, BM_StopAndFitOneElement)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
