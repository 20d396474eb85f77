// LSL streaming as a consumer sees it (docs/results/lsl.md), against the real liblsl
// (node-lsl's liblsl64.so, dlopen as tests/io/lsl): run in a private network namespace,
//   LSLAPICFG=tests/io/lsl/lsl_api.cfg tests/support/in_private_netns.sh build/tests/bench/bench_lsl_latency
//
// BM_PushToInletReceipt/<wake>: Outlet::push of one distances sample (8 float32 channels)
//   at the frame rate (93.75 Hz) -> liblsl's pull_sample returns it. p50/p99 in
//   microseconds; wake 0: the network thread drains every 2 ms, 1: pushes wake it
//   (ServerOptions::wake_on_push, what LiveLslStreams uses).
// BM_FrameEndToInletReceipt/<poll ms>: the live path of record --lsl and the studio:
//   the simulated rig in real time -> the engine -> poll_results every <poll ms> (record
//   --lsl polls every 5 ms, the studio's GUI tick is 33 ms) -> LiveLslStreams -> liblsl.
//   Latency = receipt - the frame's end on the LSL clock (its stamp + half a window;
//   the stamp's t0 is the earliest result of the first second, so this is low by that
//   result's own engine latency, tens of microseconds).
// BM_StreamingCpu/<consumer>/<wake>: CPU time of this process per second of streaming the
//   distances (8 ch), poses (56 ch) and events at the frame rate: metrack's producer and
//   network thread alone (consumer 0), and with liblsl's inlet pulling in this process too
//   (1): an upper bound of metrack's own share. Run it by itself for consumer 0
//   (--benchmark_filter=StreamingCpu/0): liblsl's own threads stay once loaded.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "core/sim/hardware.h"
#include "io/acquisition/acquisition.h"
#include "io/jobs/lsl_live.h"
#include "io/lsl/clock.h"
#include "io/lsl/outlet.h"
#include "tests/io/lsl/liblsl_api.h"

namespace {

using metrack::lsl::test::LibLsl;
constexpr double kFrameRateHz = 48000.0 / 512.0;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void report(benchmark::State& state, const std::vector<double>& latency_s) {
  state.counters["p50_us"] = 1e6 * percentile(latency_s, 0.50);
  state.counters["p99_us"] = 1e6 * percentile(latency_s, 0.99);
  state.counters["max_us"] = 1e6 * percentile(latency_s, 1.0);
  state.counters["samples"] = static_cast<double>(latency_s.size());
}

metrack::lsl::test::lsl_inlet open_inlet(const LibLsl& lsl, const char* name) {
  metrack::lsl::test::lsl_streaminfo found[2] = {};
  if (lsl.resolve_byprop(found, 2, "name", name, 1, 5.0) != 1) return nullptr;
  metrack::lsl::test::lsl_inlet in = lsl.create_inlet(found[0], 360, 0, 1);
  int32_t ec = 0;
  lsl.open_stream(in, 5.0, &ec);
  lsl.destroy_streaminfo(found[0]);
  return ec == 0 ? in : nullptr;
}

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

metrack::lsl::StreamInfo distances_info(const char* name, int channels) {
  metrack::lsl::StreamInfo s;
  s.name = name;
  s.type = "Distances";
  s.channel_count = channels;
  s.nominal_srate_hz = kFrameRateHz;
  s.source_id = name;
  return s;
}

void BM_PushToInletReceipt(benchmark::State& state) {
  const LibLsl& lsl = LibLsl::get();
  metrack::lsl::ServerOptions options;
  options.wake_on_push = state.range(0) != 0;
  metrack::lsl::Server server({distances_info("bench-push", 8)}, metrack::lsl::NetworkOptions{}, options);
  metrack::lsl::test::lsl_inlet in = open_inlet(lsl, "bench-push");
  if (!in) {
    state.SkipWithError("liblsl did not resolve or open the stream");
    return;
  }
  std::vector<float> v(8, 0.25f), got(8);
  std::vector<double> latency;
  int32_t ec = 0;
  const auto period = std::chrono::duration<double>(1.0 / kFrameRateHz);
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const double pushed = metrack::lsl::local_clock_s();
    server.outlet(0).push(v.data(), pushed);
    const double stamp = lsl.pull_sample_f(in, got.data(), 8, 5.0, &ec);
    const double received = lsl.local_clock();
    if (stamp == pushed) latency.push_back(received - pushed);
    state.PauseTiming();
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
    state.ResumeTiming();
  }
  lsl.destroy_inlet(in);
  report(state, latency);
}
BENCHMARK(BM_PushToInletReceipt)->Arg(0)->Arg(1)->Iterations(1000)->Unit(benchmark::kMicrosecond);

void BM_FrameEndToInletReceipt(benchmark::State& state) {
  const LibLsl& lsl = LibLsl::get();
  const auto poll = std::chrono::milliseconds(state.range(0));
  metrack::io::Acquisition acquisition;
  metrack::io::SourceOptions source;  // the simulated rig, in real time
  source.simulation.duration_s = 3600.0;
  acquisition.open(source, "");
  const metrack::Rig& rig = acquisition.source().rig;
  metrack::io::LslLiveOptions options;
  options.names.prefix = "bench-live";
  metrack::io::LiveLslStreams streams(rig, "paper", "", options);
  metrack::lsl::test::lsl_inlet in = open_inlet(lsl, "bench-live-distances");
  if (!in) {
    state.SkipWithError("liblsl did not resolve or open the stream");
    return;
  }
  acquisition.start();
  std::atomic<bool> done{false};
  std::thread poller([&] {
    while (!done.load()) {
      acquisition.engine()->poll_results(
          [&](const metrack::FrameResult& r, const std::vector<double>&) { streams.push_result(r); });
      std::this_thread::sleep_for(poll);
    }
  });
  const double end_after_centre_s = (rig.matched_filter_length + 1) / 2.0 / rig.sample_rate_hz;
  std::vector<float> got(static_cast<std::size_t>(rig.pair_count()));
  std::vector<double> latency;
  int32_t ec = 0;
  std::int64_t n = 0;
  for (auto _ : state) {
    const double stamp = lsl.pull_sample_f(in, got.data(), rig.pair_count(), 5.0, &ec);
    const double received = lsl.local_clock();
    // The first second anchors t0 (lsl_live.h): measured from the frame after it on.
    if (stamp != 0.0 && ++n > static_cast<std::int64_t>(1.5 * kFrameRateHz))
      latency.push_back(received - (stamp + end_after_centre_s));
  }
  done = true;
  poller.join();
  acquisition.stop();
  lsl.destroy_inlet(in);
  report(state, latency);
}
BENCHMARK(BM_FrameEndToInletReceipt)->Arg(1)->Arg(5)->Arg(33)->Iterations(1200)->Unit(benchmark::kMillisecond);

void BM_StreamingCpu(benchmark::State& state) {
  const LibLsl& lsl = LibLsl::get();
  const bool consumer = state.range(0) != 0;
  metrack::lsl::ServerOptions options;
  options.wake_on_push = state.range(1) != 0;
  metrack::lsl::StreamInfo events = distances_info("bench-cpu-events", 1);
  events.format = metrack::lsl::ChannelFormat::kString;
  events.nominal_srate_hz = 0.0;
  metrack::lsl::Server server(
      {distances_info("bench-cpu-distances", 8), distances_info("bench-cpu-poses", 56), events},
      metrack::lsl::NetworkOptions{}, options);
  std::atomic<bool> done{false};
  std::thread reader;
  if (consumer) {
    metrack::lsl::test::lsl_inlet d = open_inlet(lsl, "bench-cpu-distances");
    metrack::lsl::test::lsl_inlet p = open_inlet(lsl, "bench-cpu-poses");
    if (!d || !p) {
      state.SkipWithError("liblsl did not resolve or open the streams");
      return;
    }
    reader = std::thread([&lsl, &done, d, p] {
      std::vector<float> a(8), b(56);
      int32_t ec = 0;
      while (!done.load()) {
        lsl.pull_sample_f(d, a.data(), 8, 0.2, &ec);
        lsl.pull_sample_f(p, b.data(), 56, 0.2, &ec);
      }
      lsl.destroy_inlet(d);
      lsl.destroy_inlet(p);
    });
  }
  std::vector<float> a(8, 0.25f), b(56, 0.5f);
  const auto period = std::chrono::duration<double>(1.0 / kFrameRateHz);
  double cpu_s = 0.0, wall_s = 0.0;
  for (auto _ : state) {  // one iteration: 10 s of streaming
    const double cpu0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    auto next = t0;
    for (int k = 0; k < static_cast<int>(10.0 * kFrameRateHz); ++k) {
      const double now = metrack::lsl::local_clock_s();
      server.outlet(0).push(a.data(), now);
      server.outlet(1).push(b.data(), now);
      if (k % 94 == 0) server.outlet(2).push(std::vector<std::string>{"event"}, now);
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
    cpu_s += process_cpu_s() - cpu0;
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  done = true;
  if (reader.joinable()) reader.join();
  state.counters["cpu_percent_of_a_core"] = 100.0 * cpu_s / wall_s;
}
BENCHMARK(BM_StreamingCpu)->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1})->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
