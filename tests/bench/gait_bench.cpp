// analyze_gait on one hour of a session's frames (issue 12): 337,500 frames
// of 8 pairs, the knee pairs walking at 0.9 strides/s with noise and 1 % n/a.
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/gait/gait_analysis.h"
#include "core/units.h"

namespace {

metrack::gait::GaitInput hour_of_gait() {
  constexpr int kFrames = 337'500;
  constexpr double kFrameS = 512.0 / 48000.0;
  metrack::gait::GaitInput in;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.001);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int p = 0; p < 8; ++p) in.pairs.push_back({"P" + std::to_string(p), {}});
  in.knee_pair = {4, 1};
  for (int i = 0; i < kFrames; ++i) {
    const double t = (i + 0.5) * kFrameS;
    in.time_s.push_back(t);
    for (int p = 0; p < 8; ++p) {
      const double ph = 0.9 * t + 0.5 * (p % 2) + 0.02 * std::sin(metrack::kTwoPi * 0.03 * t);
      double d = ph - 0.72 - std::round(ph - 0.72);
      const double v = 0.32 - 0.045 * std::exp(-d * d / 0.0144) + noise(rng);
      in.pairs[p].distance_m.push_back(u(rng) < 0.01 ? std::numeric_limits<double>::quiet_NaN()
                                                     : v);
    }
  }
  return in;
}

void BM_GaitAnalysisOneHour(benchmark::State& state) {
  const metrack::gait::GaitInput in = hour_of_gait();
  std::size_t strides = 0;
  for (auto _ : state) {
    const metrack::gait::GaitReport r = metrack::gait::analyze_gait(in);
    strides = r.legs[0].strides.size() + r.legs[1].strides.size();
    benchmark::DoNotOptimize(strides);
  }
  state.counters["frames"] = static_cast<double>(in.time_s.size());
  state.counters["strides"] = static_cast<double>(strides);
}
BENCHMARK(BM_GaitAnalysisOneHour)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
