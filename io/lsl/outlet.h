#pragma once
// metrack's LSL outlets (docs/dev/decisions/0036-lsl-protocol-110.md): streams that liblsl
// peers resolve and read. One Server owns a process's outlets and one network thread
// that answers discovery (UDP 16571 and each stream's service port: LSL:shortinfo,
// LSL:timedata) and serves each stream's TCP data port (LSL:fullinfo,
// LSL:streamfeed/110). The producer hands samples over through a lock-free SPSC
// queue (readerwriterqueue) and never waits for the network.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/lsl/net.h"
#include "io/lsl/stream_info.h"

namespace metrack::lsl {

struct ServerOptions {
  // A consumer gets at most this much backlog (liblsl's outlet max_buffered, in
  // seconds of the nominal rate; an irregular stream counts 100 samples a second),
  // further capped by the consumer's own Max-Buffer-Length. Past it the oldest
  // samples waiting for that consumer are dropped; the producer never notices.
  double max_buffered_s = 360.0;
  // Hand-over queue between producer and network thread, in seconds of the nominal
  // rate (at least 256 samples). A full queue drops the new sample (Outlet::dropped).
  double handover_s = 2.0;
  // Each push also wakes the network thread (an eventfd write: one system call, so not
  // for a real-time thread), which then sends the sample at once instead of at its next
  // 2 ms poll, and otherwise sleeps up to 50 ms: lower latency and fewer wake-ups
  // (docs/results/lsl.md). Off: push() makes no system call.
  bool wake_on_push = false;
};

class Server;

// The producer's side of one stream. Call push from one thread only (single producer).
class Outlet {
 public:
  // Hands one sample (info().channel_count values) with its LSL-clock time stamp to
  // the network thread. No allocation, no lock, no system call (unless
  // ServerOptions::wake_on_push): safe in a real-time thread. Returns false (and counts
  // a drop) when the hand-over queue is full.
  bool push(const float* values, double time_s);
  // The same for a string stream; copies the strings (allocates: not for a
  // real-time thread).
  bool push(const std::vector<std::string>& values, double time_s);

  const StreamInfo& info() const;  // as served: uid, created_at, ports filled in
  std::uint64_t dropped() const;   // samples the full hand-over queue refused
  int consumers() const;           // streamfeed connections being served now

  struct State;
  explicit Outlet(State* state) : state_(state) {}

 private:
  State* state_;
};

class Server {
 public:
  // Binds every socket (throws metrack::Error saying which and why) and starts the
  // network thread. Each info needs name, type, channel_count, nominal rate, format and
  // source_id; uid, created_at, session_id "default", hostname and ports are filled in.
  Server(std::vector<StreamInfo> infos, const NetworkOptions& network, const ServerOptions& options = {});
  // Sends what was pushed to the consumers that keep reading (at most 1 s), then
  // closes every connection and socket.
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  Outlet& outlet(std::size_t k);
  std::size_t size() const;
  // A message for each problem the network thread met since the last call (a
  // consumer dropped for a malformed request, a multicast group not joined, ...).
  std::vector<std::string> take_notes();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metrack::lsl
