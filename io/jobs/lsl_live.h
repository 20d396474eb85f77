#pragma once
// The LSL streams of a live engine (docs/user/lsl.md#live): `record --lsl` and the
// studio's streaming toggle both feed them with the engine's results as they poll them
// (a control or GUI thread, never the audio callback). The engine hands results over
// through its lock-free results ring, these streams hand samples to the network thread
// through the outlets' lock-free queues (io/lsl/outlet.h): no consumer, slow or gone,
// can slow acquisition or the session.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/jobs/lsl_stream.h"

namespace metrack::io {

// What `record --lsl` and the studio ask for: the streams' names and where they are served.
struct LslLiveOptions {
  LslStreamNames names;
  lsl::NetworkOptions network;
  // record: seconds to wait for a first consumer of the distances before the recording
  // starts (0: start at once), so that a consumer started first misses nothing.
  double wait_for_consumer_s = 0.0;
};

// The streams of a live run: PREFIX-distances, PREFIX-events and, when the rig has
// poses (rig_has_poses), PREFIX-poses. A frame's stamp is its centre on the LSL clock:
// t0 + time_s, with t0 = min over the run's first second of frames of (LSL time the
// result was seen - end / fs): the latest estimate of when the run's sample 0 was
// captured that no frame contradicts; fixed after that second
// (docs/user/lsl.md#time-stamps). Events are stamped t0 + their session time, the
// clock of the distances. One thread calls everything.
class LiveLslStreams {
 public:
  // Binds the sockets; throws metrack::Error naming the socket.
  LiveLslStreams(const Rig& rig, const std::string& estimator, const std::string& calibration_json,
                 const LslLiveOptions& options);
  // A new engine run (the engine restarted at sample 0, e.g. for a recording): t0 is
  // estimated again from its first second. The outlets and their consumers stay.
  void restart();
  // Distances (and poses): no allocation or lock.
  void push_result(const FrameResult& result);
  // An event at session time `time_s` (the engine's add_event time, a coil alarm's frame).
  void push_event(double time_s, const std::string& label);
  // A marker at the run's sample 0 ("session start: s.h5"), pushed as soon as t0 is
  // fixed (or at the run's end when it is shorter than that).
  void mark_start(const std::string& label);
  // A marker at the end of the session's last frame ("session stop: duration reached"),
  // a session of `frames` rows: frames x frame_size / fs (each row ends a frame size
  // later, io/record/session_record.h), whether or not the poller saw that frame;
  // pushes a pending start marker first.
  void mark_stop(const std::string& label, std::int64_t frames);

  bool has_poses() const { return server_->size() > kPosesOutlet; }
  std::uint64_t dropped() const;
  int consumers() const;  // of the distances stream
  const std::vector<std::string>& stream_names() const { return names_; }
  std::vector<std::string> take_notes() { return server_->take_notes(); }

 private:
  void push_pending_start();
  std::unique_ptr<lsl::Server> server_;
  std::vector<std::string> names_;
  std::vector<float> scratch_, pose_scratch_;
  double sample_rate_hz_ = 0.0;
  int frame_size_ = 0;
  double t0_ = 0.0;
  bool anchored_ = false, fixed_ = false;
  std::string pending_start_;
  bool start_pending_ = false;
};

}  // namespace metrack::io
