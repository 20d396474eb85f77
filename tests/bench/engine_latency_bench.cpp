// Real-time engine latency and load (issue 5): 10 s of the simulated rig's
// audio, rendered beforehand, replayed through the engine paced at 1x in
// 512-sample blocks (as an audio callback delivers them). Reported:
//   latency_median_us, latency_p99_us: from a frame's last sample arriving
//     in the device callback to its distances being published (inside the
//     engine: queue hand-off, wake-up of the DSP thread, the frame pipeline);
//   cpu_ms_per_audio_s: CPU time of the whole process per second of audio
//     (every engine thread; the replay thread only copies). With /rec, the
//     HDF5 session (raw samples compressed) is written as well.
// One iteration = 10 s of wall time.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <memory>
#include <vector>

#include "core/sim/simulator.h"
#include "io/device/replay_device.h"
#include "io/engine/engine.h"
#include "io/record/session_record.h"

namespace {

struct Audio {
  metrack::sim::Simulator simulator{metrack::sim::SimulationConfig{}};
  std::vector<float> samples;
  int channels = simulator.channel_count();
  std::int64_t frames = 10 * 48000;
  Audio() {
    samples.resize(static_cast<std::size_t>(frames) * channels);
    simulator.render(samples.data(), frames);
  }
};

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void BM_EngineLatency(benchmark::State& state) {
  static Audio audio;
  const bool record = state.range(0) != 0;
  std::vector<double> all;
  double cpu_s = 0.0, audio_s = 0.0;
  int run = 0;
  for (auto _ : state) {
    std::int64_t next = 0;
    metrack::io::ReplayOptions ro;
    ro.real_time = true;
    ro.block_frames = 512;
    metrack::io::ReplayDevice device(
        "replay:memory", audio.channels, 48000.0, audio.frames,
        [&](float* out, metrack::SampleIndex n) {
          const std::int64_t take = std::min<std::int64_t>(n, audio.frames - next);
          std::copy_n(audio.samples.data() + next * audio.channels, take * audio.channels, out);
          next += take;
          return static_cast<metrack::SampleIndex>(take);
        },
        ro);
    metrack::io::Engine engine(audio.simulator.rig());
    std::unique_ptr<metrack::io::SessionRecordTarget> target;
    const auto path =
        std::filesystem::temp_directory_path() /
        ("metrack-bench-" + std::to_string(::getpid()) + "-" + std::to_string(run++) + ".h5");
    if (record)
      target = std::make_unique<metrack::io::SessionRecordTarget>(
          path.string(), audio.simulator.rig(), audio.channels);
    const double cpu0 = process_cpu_s();
    engine.start(device, target.get());
    while (!engine.wait_stopped(std::chrono::milliseconds(100))) {
    }
    engine.stop();
    cpu_s += process_cpu_s() - cpu0;
    audio_s += static_cast<double>(audio.frames) / 48000.0;
    const auto h = engine.latency_history_us();
    all.insert(all.end(), h.begin(), h.end());
    target.reset();
    std::filesystem::remove(path);
    if (engine.stats().overruns != 0) state.SkipWithError("overruns");
  }
  std::sort(all.begin(), all.end());
  auto pct = [&](double q) {
    return all.empty() ? 0.0 : all[static_cast<std::size_t>(q * (all.size() - 1))];
  };
  state.counters["latency_median_us"] = pct(0.5);
  state.counters["latency_p99_us"] = pct(0.99);
  state.counters["latency_max_us"] = all.empty() ? 0.0 : all.back();
  state.counters["cpu_ms_per_audio_s"] = 1e3 * cpu_s / audio_s;
  state.counters["frames"] = static_cast<double>(all.size());
}

BENCHMARK(BM_EngineLatency)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("rec")
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
