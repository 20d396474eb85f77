#pragma once
// record --lsl-reference (docs/user/lsl.md#reference-from-motion-capture): the optical
// reference of a recording taken live from a motion-capture LSL stream of rigid bodies
// (io/lsl/reference_inlet.h), put on the session's clock and stored in the session as
// its reference (io/session_h5/session_reference.h).
//
// Session time t is LSL clock time session_start_lsl_s + t. The anchor is the one the
// distance outlet stamps with (io/jobs/lsl_stream.h, LiveLslStreams): the earliest
// (LSL time a result was seen - end / fs) over the first second of frames, then fixed.
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "core/reference.h"
#include "io/lsl/reference_inlet.h"
#include "io/session_h5/session_reference.h"

namespace metrack {
struct Rig;
struct FrameResult;
}  // namespace metrack

namespace metrack::io {

class SessionClockAnchor {
 public:
  explicit SessionClockAnchor(double sample_rate_hz) : sample_rate_hz_(sample_rate_hz) {}
  void push(const FrameResult& result);  // a result as it is seen
  bool anchored() const { return anchored_; }
  double session_start_lsl_s() const { return t0_; }
  double sample_rate_hz() const { return sample_rate_hz_; }

 private:
  double sample_rate_hz_;
  double t0_ = 0.0;
  bool anchored_ = false;
};

// `track` (times on the LSL clock) on session time: every time minus session_start_lsl_s.
ReferenceTrack to_session_time(ReferenceTrack track, double session_start_lsl_s);

// Each pair's reference distance ([pair][frame]) at `frame_times_s` from a track on
// session time; a pair "A-S" whose nodes A and S the track lacks gets NaN. Interpolation
// as core/reference.h (never across a gap longer than kMaxReferenceGapS).
std::vector<std::vector<double>> pair_reference_distances(const ReferenceTrack& track,
                                                          const std::vector<std::string>& pair_names,
                                                          const std::vector<double>& frame_times_s);

// The nodes of `rig` (actuators, then sensors).
std::vector<std::string> rig_nodes(const Rig& rig);

// Checks a map against a rig for record and the studio alike: every node one of the
// rig's, at least one actuator and one sensor. Throws metrack::Error naming the entry.
void check_map_nodes(const lsl::RigidBodyMap& map, const Rig& rig);

// The studio's Live view of the reference (docs/user/lsl.md#reference-from-motion-capture):
// the frames it was shown get their reference distances (and the estimate's error) once
// the stream has covered their time: a mocap sample arrives after the frame it belongs to.
// GUI thread only; the inlet reads on its own thread.
class LiveReferenceFeed {
 public:
  LiveReferenceFeed(const lsl::ReferenceInletOptions& options, const Rig& rig);
  // A frame as the GUI polls it (the anchor, as the recorder's; a new start re-anchors).
  void push(const FrameResult& result);
  struct Ready {
    double time_s = 0.0;
    std::vector<double> reference_m, error_m;  // per pair; NaN where none
  };
  // The frames now covered by the stream (or waiting longer than 1 s: NaN), oldest first.
  std::vector<Ready> take();
  // "Qualisys: 1234 samples, clock offset +0.012 ms" or why the stream was dropped.
  std::string status() const;
  const lsl::StreamInfo& info() const { return inlet_->info(); }

 private:
  std::unique_ptr<lsl::ReferenceInlet> inlet_;
  std::vector<std::string> pair_names_;
  SessionClockAnchor anchor_;
  double last_time_s_ = 0.0;
  struct Pending {
    double time_s;
    std::vector<double> estimate_m;
  };
  std::deque<Pending> pending_;
};

class LslReferenceRecorder {
 public:
  // Checks that every node of the map is one of the rig's and that the map covers both
  // nodes of a pair, then opens the inlet; throws metrack::Error naming the problem.
  LslReferenceRecorder(const lsl::ReferenceInletOptions& options, const Rig& rig);
  void push_result(const FrameResult& result) { anchor_.push(result); }
  // After the session closed: stops the inlet and stores its reference in the session.
  // Returns what it did, one line each ("reference: ..."), and `warnings` what went wrong.
  std::vector<std::string> store(const std::string& session_path, std::vector<std::string>& warnings);

 private:
  std::unique_ptr<lsl::ReferenceInlet> inlet_;
  SessionClockAnchor anchor_;
  std::string mapping_;
};

}  // namespace metrack::io
