// Opening a session for review (issue 12: a 1-hour session, 337,500 frames, opens in
// <= 1 s without reading raw samples, and the overview redraws in <= 50 ms): the
// SessionOverview (metadata, events, min/max pyramids of every pair's distance and
// reference, read in windows), then the envelopes of an overview strip of 1,600 pixel
// columns for all 8 pairs, and a zoomed window of 10 s read from the file. The session
// (simulated gait, no raw samples) is recorded once into a temporary folder and removed
// at exit.
#include <benchmark/benchmark.h>

#include <string>

#include "io/review/session_overview.h"
#include "tests/bench/bench_session.h"

namespace {

const std::string& hour_session() {
  return metrack::bench::bench_session("hour.h5", {.seconds = 3600});
}

void BM_OpenHourSessionWithOverview(benchmark::State& state) {
  const std::string& path = hour_session();
  for (auto _ : state) {
    const metrack::io::SessionOverview overview(path);
    benchmark::DoNotOptimize(overview.frame_count());
  }
}

void BM_OverviewEnvelopesAllPairs(benchmark::State& state) {
  const metrack::io::SessionOverview overview(hour_session());
  for (auto _ : state) {
    for (std::size_t p = 0; p < 8; ++p) {
      auto d = overview.distance_envelope(p, 0, overview.frame_count(), 1600);
      auto r = overview.reference_envelope(p, 0, overview.frame_count(), 1600);
      benchmark::DoNotOptimize(d);
      benchmark::DoNotOptimize(r);
    }
  }
  state.counters["frames"] = static_cast<double>(overview.frame_count());
}

void BM_ReadTenSecondWindow(benchmark::State& state) {
  const metrack::io::SessionOverview overview(hour_session());
  std::int64_t first = 0;
  for (auto _ : state) {
    auto w = overview.reader().read_frames(first, 938);
    benchmark::DoNotOptimize(w);
    first = (first + 100003) % (overview.frame_count() - 938);
  }
}

}  // namespace

BENCHMARK(BM_OpenHourSessionWithOverview)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_OverviewEnvelopesAllPairs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadTenSecondWindow)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
