#pragma once
// metrack's results as Lab Streaming Layer streams (docs/user/lsl.md): a distances stream
// (float32, one channel per pair, NaN where invalid, at the frame rate) and a string
// marker stream of the session's events. `metrack stream` replays a recorded session in
// real time; record --lsl feeds the same streams live (LiveLslStreams).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/jobs/job.h"
#include "io/lsl/net.h"
#include "io/lsl/outlet.h"
#include "io/lsl/stream_info.h"

namespace metrack {
struct Rig;
}

namespace metrack::io {

struct SessionLayout;

struct LslStreamNames {
  std::string prefix = "metrack";  // streams PREFIX-distances and PREFIX-events
};

// The two stream infos of a rig's results: PREFIX-distances (type "Distances", one
// float32 channel per pair labelled as the pair, unit metres, with its actuator and
// sensor; <desc> also holds the rig fingerprint, estimator and calibration id) and
// PREFIX-events (type "Markers", one string channel, irregular rate). Both source_ids
// derive from the rig fingerprint, so they stay the same for a rig across runs.
std::vector<lsl::StreamInfo> result_stream_infos(const Rig& rig, const SessionLayout& layout,
                                                 const LslStreamNames& names);

// A short, stable id of a calibration's JSON text ("none" for none).
std::string calibration_id(const std::string& calibration_json);

struct StreamSessionOptions {
  std::string session_path;
  double rate = 1.0;  // replay speed (1: real time)
  LslStreamNames names;
  lsl::NetworkOptions network;
  // Seconds to wait for a first consumer before the replay starts (0: start at once).
  double wait_for_consumer_s = 0.0;
};

struct StreamSessionReport {
  std::int64_t frames = 0, events = 0;  // pushed
  std::uint64_t dropped = 0;            // refused by a full hand-over queue
  bool cancelled = false;
  std::vector<std::string> stream_names, notes;
};

// Replays the session's frames and events as the two streams. Frame k is pushed when
// the LSL clock reaches t0 + (time_s[k] + half a window) / rate and stamped
// t0 + time_s[k] / rate: the LSL time of its frame's centre (core/frame_time.h), with t0
// the LSL time the replay's first sample stands for. Throws metrack::Error naming the
// file or the socket.
StreamSessionReport stream_session(const StreamSessionOptions& options, const JobContext& ctx,
                                   const std::function<void(const std::vector<lsl::StreamInfo>&)>& started = {});

// The streams of a live recording: one push per frame, from the thread that delivers
// frames (no allocation, lock or system call on the distances path).
class LiveLslStreams {
 public:
  LiveLslStreams(const Rig& rig, const SessionLayout& layout, const LslStreamNames& names,
                 const lsl::NetworkOptions& network);
  // time_s: the frame's time in the recording (core/frame_time.h); its LSL stamp is
  // start_lsl_s + time_s, start_lsl_s the LSL clock at the recording's first sample.
  void push_frame(double time_s, const double* distance_m, const std::uint8_t* reason);
  void push_event(double time_s, const std::string& label);
  void set_start(double start_lsl_s) { start_lsl_s_ = start_lsl_s; }
  std::uint64_t dropped() const;

 private:
  std::unique_ptr<lsl::Server> server_;
  std::vector<float> scratch_;
  double start_lsl_s_ = 0.0;
};

}  // namespace metrack::io
