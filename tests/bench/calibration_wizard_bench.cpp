// The calibration wizard's overhead besides training (issue 11: <= 2 s for 10 minutes of
// recordings): loading (each recording's 18 channels through the frame engine once, to
// the per-frame field ratios io::load_recordings keeps) and aligning each optical
// reference in time (io::align_recording: +-2 s coarse, 1 ms fine). Data: five simulated
// 2-minute gait recordings (audio + reference, 2 GB of WAV), made once in a temporary
// folder that is removed at exit.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "io/jobs/calibrate.h"
#include "io/jobs/simulate.h"

namespace {

constexpr int kRecordings = 5;
constexpr double kSeconds = 120.0;

const std::filesystem::path& folder() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("metrack-bench-wizard-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] { std::filesystem::remove_all(folder()); });
    return d;
  }();
  return dir;
}

const std::vector<std::string>& specs() {
  static const std::vector<std::string> s = [] {
    std::vector<std::string> out;
    for (int k = 1; k <= kRecordings; ++k) {
      metrack::io::SimulateOptions sim;
      sim.duration_s = kSeconds;
      sim.seed = static_cast<std::uint64_t>(k);
      sim.out_dir = (folder() / ("g" + std::to_string(k))).string();
      metrack::io::run_simulate(sim);
      out.push_back(sim.out_dir + "/rig.json:" + sim.out_dir + "/raw.wav:" + sim.out_dir +
                    "/reference.tsv");
    }
    return out;
  }();
  return s;
}

void BM_WizardLoadTenMinutes(benchmark::State& state) {
  const auto& s = specs();
  for (auto _ : state) {
    auto loaded = metrack::io::load_recordings(s, "", {}, static_cast<int>(state.range(0)));
    for (const auto& r : loaded)
      if (!r.fields) state.SkipWithError(r.error.c_str());
    benchmark::DoNotOptimize(loaded);
  }
  state.counters["audio_s"] = kRecordings * kSeconds;
}

void BM_WizardAlignTenMinutes(benchmark::State& state) {
  auto loaded = metrack::io::load_recordings(specs(), "", {}, 2);
  for (auto _ : state) {
    for (auto& r : loaded) metrack::io::align_recording(*r.fields);
  }
  state.counters["offset_ms"] = 1000.0 * loaded.front().fields->reference_offset_s;
}

// What the wizard does between adding recordings and training, on every core.
void BM_WizardOverheadTenMinutes(benchmark::State& state) {
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  metrack::io::ReferenceAlignment align;
  align.mode = metrack::io::ReferenceAlignment::Mode::kAuto;
  for (auto _ : state) {
    auto loaded = metrack::io::load_recordings(specs(), "", align, threads);
    for (const auto& r : loaded)
      if (!r.fields) state.SkipWithError(r.error.c_str());
    benchmark::DoNotOptimize(loaded);
  }
  state.counters["threads"] = threads;
}

}  // namespace

BENCHMARK(BM_WizardLoadTenMinutes)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK(BM_WizardAlignTenMinutes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(BM_WizardOverheadTenMinutes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK_MAIN();
