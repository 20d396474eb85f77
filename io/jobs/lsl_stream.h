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
struct FrameResult;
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

// What `record --lsl` asks for: the streams' names and where they are served.
struct LslLiveOptions {
  LslStreamNames names;
  lsl::NetworkOptions network;
};

// The streams of a live recording, fed with the engine's results as the record job
// polls them (its control thread, not the audio callback; no allocation or lock on
// the distances path). A frame's stamp is its centre on the LSL clock: t0 + time_s,
// with t0 = min over the first second's frames of (LSL time the result was seen -
// end / fs): the latest estimate of when the recording's sample 0 was captured that
// no frame contradicts; fixed after that second (docs/user/lsl.md#time-stamps).
class LiveLslStreams {
 public:
  LiveLslStreams(const Rig& rig, const std::string& estimator, const std::string& calibration_json,
                 const LslLiveOptions& options);
  void push_result(const FrameResult& result);
  void push_event(double time_s, const std::string& label);
  std::uint64_t dropped() const;
  std::vector<std::string> take_notes() { return server_->take_notes(); }

 private:
  std::unique_ptr<lsl::Server> server_;
  std::vector<float> scratch_;
  double sample_rate_hz_ = 0.0;
  double t0_ = 0.0;
  bool anchored_ = false;
};

}  // namespace metrack::io
