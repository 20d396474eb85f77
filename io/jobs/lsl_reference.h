#pragma once
// record --lsl-reference (docs/user/lsl.md#reference-from-motion-capture): the optical
// reference of a recording taken live from a motion-capture LSL stream of rigid bodies
// (io/lsl/reference_inlet.h), put on the session's clock and stored in the session as
// its reference (io/session_h5/session_reference.h).
//
// Session time t is LSL clock time session_start_lsl_s + t. The anchor is the one the
// distance outlet stamps with (io/jobs/lsl_stream.h, LiveLslStreams): the earliest
// (LSL time a result was seen - end / fs) over the first second of frames, then fixed.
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
