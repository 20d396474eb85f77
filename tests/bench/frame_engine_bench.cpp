// Frame-engine throughput (issue 2): the full 2 x 4 rig, 18 channels at 48 kHz,
// reported as a real-time factor on one core (items/s = frames/s; the
// "x_realtime" counter = seconds of audio per second of CPU).
#include <benchmark/benchmark.h>

#include <vector>

#include "core/pipeline.h"
#include "core/sim/simulator.h"

namespace {

using metrack::FramePipeline;
using metrack::FrameResult;

struct Fixture {
  metrack::sim::Simulator simulator;
  std::vector<float> audio;
  int channels;
  int frames;
  explicit Fixture(int frames_to_render)
      : simulator([] {
          metrack::sim::SimulationConfig c;
          c.motion.scenario = metrack::sim::Scenario::kGait;
          return c;
        }()),
        channels(simulator.channel_count()),
        frames(frames_to_render) {
    audio.resize(static_cast<std::size_t>(frames) * 512 * channels);
    simulator.render(audio.data(), frames * 512);
  }
};

// arg 0: the paper's estimator; 1: with the precise estimator's slope fit
// (PipelineOptions::amplitude_slopes: first moments per block and a joint
// fit per window), side by side in one run.
void BM_FrameEngine(benchmark::State& state) {
  static Fixture fx(938);  // 10 s of audio, replayed in a loop
  metrack::PipelineOptions options;
  options.input_channel_count = fx.channels;
  options.amplitude_slopes = state.range(0) != 0;
  FramePipeline pipeline(fx.simulator.rig(), options);
  FrameResult result = pipeline.make_result();
  int f = 0;
  for (auto _ : state) {
    pipeline.process_frame(&fx.audio[static_cast<std::size_t>(f) * 512 * fx.channels], result);
    benchmark::DoNotOptimize(result.pairs[0].distance_m);
    f = (f + 1) % fx.frames;
  }
  state.SetItemsProcessed(state.iterations());
  // One frame is 512 / 48000 s of audio.
  state.counters["x_realtime"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 512.0 / 48000.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FrameEngine)->ArgName("slopes")->Arg(0)->Arg(1)->MinTime(2.0);

void BM_Simulator(benchmark::State& state) {
  metrack::sim::SimulationConfig c;
  metrack::sim::Simulator sim(c);
  std::vector<float> buf(512 * sim.channel_count());
  for (auto _ : state) {
    sim.render(buf.data(), 512);
    benchmark::DoNotOptimize(buf[0]);
  }
  state.counters["x_realtime"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 512.0 / 48000.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Simulator);

}  // namespace

BENCHMARK_MAIN();
