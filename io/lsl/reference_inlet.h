#pragma once
// The optical reference live from a motion-capture LSL stream of rigid bodies
// (docs/user/lsl.md#reference-from-motion-capture): resolved by name, read by the inlet
// on a thread of its own, its bodies mapped to rig nodes (rigid_body.h), every sample's
// outlet time stamp put on this machine's LSL clock with LSL:timedata time correction
// (re-measured every correction_interval_s; each estimate is kept, and a sample takes
// the newest one before it). Never blocks its callers beyond a short lock.
//
// Bounded: the stream's info by stream_info.h and rigid_body.h, the samples kept by
// max_duration_s at the stream's rate (past it the capture stops with a note). A stream
// that breaks its own info (rigid_body.h's sample checks, time stamps that do not
// increase, more samples per second of its stamps than 1.5 x its nominal rate + 10) is
// dropped: the capture keeps what came before and says why.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/reference.h"
#include "io/lsl/net.h"
#include "io/lsl/rigid_body.h"
#include "io/lsl/stream_info.h"

namespace metrack::lsl {

struct ReferenceInletOptions {
  std::string stream_name;
  RigidBodyMap map;  // body -> rig node
  NetworkOptions network;
  double resolve_timeout_s = 5.0;
  double correction_interval_s = 5.0;
  double max_duration_s = 4.0 * 3600.0;
};

// The clock offsets used: at local LSL time time_s, local clock - outlet clock was
// offset_s (Inlet::time_correction).
struct ClockOffsets {
  std::vector<double> time_s, offset_s;
};

struct ReferenceCapture {
  StreamInfo info;  // the fullinfo
  RigidBodyMap map;
  // Times on this machine's LSL clock (outlet stamp + offset); nodes = the mapped nodes.
  ReferenceTrack track;
  ClockOffsets offsets;
  std::size_t skipped = 0;  // samples left out: before the previous one once offset (a clock step)
  std::string dropped;  // why the stream was dropped or the capture stopped; empty: it was not
};

class ReferenceInlet {
 public:
  // Resolves the stream, connects, checks its layout and the map, measures the clock
  // offset once, then starts reading. Throws metrack::Error naming the stream (not
  // found within the timeout, not a rigid-body stream, a body the map names missing).
  explicit ReferenceInlet(const ReferenceInletOptions& options);
  ~ReferenceInlet();
  ReferenceInlet(const ReferenceInlet&) = delete;
  ReferenceInlet& operator=(const ReferenceInlet&) = delete;

  const StreamInfo& info() const { return info_; }
  // What arrived so far (a copy; the Live view takes its tail with `since_s`: samples at
  // or after that local LSL time only).
  ReferenceCapture snapshot(double since_s = -1e300) const;
  // Stops reading and returns everything (then snapshot() returns the same).
  ReferenceCapture finish();
  // Samples taken so far.
  std::size_t samples() const;

 private:
  void run(std::stop_token stop);
  struct State;
  std::string origin_;
  StreamInfo info_;
  std::unique_ptr<State> state_;
  std::jthread thread_;
};

}  // namespace metrack::lsl
