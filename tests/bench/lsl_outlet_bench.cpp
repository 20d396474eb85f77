// What Outlet::push costs the producer (io/lsl/outlet.h): one 64-channel float32 sample
// handed over to the network thread, with no consumer, and with a consumer that
// connected and never reads (its backlog full, oldest samples dropped). The producer
// pushes at 10 kHz with a short pause every 16 samples so the hand-over queue never fills
// (a full queue would time the refusal instead). Run in a private network namespace:
//   tests/support/in_private_netns.sh build/tests/bench/bench_lsl_outlet
#include <benchmark/benchmark.h>

#include <sys/socket.h>

#include <chrono>
#include <thread>
#include <vector>

#include "io/lsl/net.h"
#include "io/lsl/outlet.h"
#include "io/lsl/protocol.h"

namespace {

metrack::lsl::StreamInfo info() {
  metrack::lsl::StreamInfo s;
  s.name = "bench";
  s.type = "Distances";
  s.channel_count = 64;
  s.nominal_srate_hz = 10000.0;
  s.source_id = "bench";
  return s;
}

void push(benchmark::State& state, bool stalled_consumer) {
  metrack::lsl::ServerOptions options;
  options.max_buffered_s = 0.1;  // 1000 samples of backlog for the stalled consumer
  metrack::lsl::Server server({info()}, metrack::lsl::NetworkOptions{}, options);
  metrack::lsl::Outlet& outlet = server.outlet(0);
  metrack::lsl::Fd consumer;
  if (stalled_consumer) {
    consumer = metrack::lsl::tcp_connect("127.0.0.1", outlet.info().v4data_port, 5.0);
    metrack::lsl::FeedRequest r;
    r.protocol_version = 110;
    r.uid = outlet.info().uid;
    r.value_size = 4;
    r.max_buffer_length = 1000000;
    const std::string head = metrack::lsl::format_feed_request(r, outlet.info());
    (void)send(consumer.get(), head.data(), head.size(), MSG_NOSIGNAL);
    while (outlet.consumers() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::vector<float> v(64, 0.5f);
  std::int64_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(outlet.push(v.data(), static_cast<double>(n)));
    if (++n % 16 == 0) {
      state.PauseTiming();
      std::this_thread::sleep_for(std::chrono::microseconds(1600));
      state.ResumeTiming();
    }
  }
  state.counters["dropped"] = static_cast<double>(outlet.dropped());
}

void BM_OutletPush_NoConsumer(benchmark::State& state) { push(state, false); }
void BM_OutletPush_StalledConsumer(benchmark::State& state) { push(state, true); }
BENCHMARK(BM_OutletPush_NoConsumer)->Iterations(20000);
BENCHMARK(BM_OutletPush_StalledConsumer)->Iterations(20000);

}  // namespace

BENCHMARK_MAIN();
