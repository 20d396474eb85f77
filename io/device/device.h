#pragma once
// One device interface for every source of samples: the simulated rig, an
// audio interface (PortAudio) and the replay of a recording.
//
// Lifecycle (every implementation):
//   construct (cheap; may throw if the device cannot exist)
//   -> open(rig, sink) [control thread]: checks channel counts and rate
//      against the rig, allocates everything, throws metrack::Error naming
//      the mismatch
//   -> start() [control thread]: samples begin to flow; sink.on_input() is
//      called from the device's own thread (PortAudio callback or the
//      device's pacing thread) with consecutive blocks of any size
//   -> stop() [any thread, idempotent, returns once no callback runs any more]
//   -> start() again is allowed; the destructor stops.
// A device that fails while running (unplugged, read error, end of a replay)
// calls sink.on_stopped(reason) once from its thread and delivers nothing more.
//
// Real time: on_input must not allocate, lock, log or do I/O; implementations
// must not either on the path that calls it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/rig.h"

namespace metrack::io {

struct DeviceInfo {
  std::string name;         // e.g. "sim", "portaudio:pulse", "replay:walk1.wav"
  int input_channels = 0;   // delivered to on_input, interleaved
  int output_channels = 0;  // driven by the device (coils, Helmholtz noise)
  double sample_rate_hz = 0.0;
  bool real_time = true;    // false for replay as fast as possible
};

// Why a stream ended (recorded in the session's end_reason).
struct StopReason {
  enum class Kind { kRequested, kEndOfInput, kDeviceFailed } kind = Kind::kRequested;
  std::string message;
};

// What the device itself says about a run (docs/user/live.md#latency-and-xruns):
// the latency its host reports and the blocks the host lost. Read from any
// thread (lock-free in every implementation); the counters start at 0 with
// each start() and keep their values after stop() until the next start().
struct DeviceHealth {
  // The host's figures for the opened streams, seconds; absent for a device
  // without a host (the simulated rig, a replay).
  std::optional<double> input_latency_s, output_latency_s;
  // From the streams' time stamps: output sample n comes back through a
  // cable from output to input as input sample n + this. Absent until both
  // streams have run (and for devices without a host).
  std::optional<double> loopback_offset_samples;
  // Callbacks the host flagged as input overflow (samples lost before metrack
  // saw them) and output underflow (a gap played on the coils). Always 0 for
  // a device that cannot lose samples (simulated, replay).
  std::uint64_t input_overflows = 0;
  std::uint64_t output_underflows = 0;
  // "input latency 21.3 ms, output latency 100.0 ms; 0 input overflows,
  // 0 output underflows", or "no latency (no audio host); ..." without them.
  std::string to_string() const;
};

class DeviceSink {
 public:
  virtual ~DeviceSink() = default;
  // frames x channels interleaved, in units of full scale. Device thread.
  virtual void on_input(const float* interleaved, int frames) = 0;
  // Once, from the device thread, when the stream ends by itself.
  virtual void on_stopped(const StopReason& reason) = 0;
  // Devices that are not paced by hardware (replay or simulation as fast as
  // possible) call this before each block: it returns once the sink can take
  // `frames` more frames without dropping any (or when the sink is stopping).
  // Real-time devices never call it.
  virtual void wait_for_space(int frames) { (void)frames; }
};

class Device {
 public:
  virtual ~Device() = default;
  virtual DeviceInfo info() const = 0;
  virtual void open(const Rig& rig, DeviceSink& sink) = 0;
  virtual void start() = 0;
  virtual void stop() = 0;
  // Sources that know the truth (the simulated rig, a replay with its optical
  // reference) give each pair's reference distance at time t (seconds after
  // the first sample); called from the engine's worker thread, must be
  // thread-safe. Others return false.
  virtual bool reference_distances_m(double t_s, std::vector<double>& out) const {
    (void)t_s;
    (void)out;
    return false;
  }
  // Latency and lost blocks of the current (or last) run; any thread, never
  // blocks. A device without a host has none of either: the default.
  virtual DeviceHealth health() const { return {}; }
};

}  // namespace metrack::io
