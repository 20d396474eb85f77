#pragma once
// metrack's results as Lab Streaming Layer streams (docs/user/lsl.md): a distances stream
// (float32, one channel per pair, NaN where invalid, at the frame rate), a string
// marker stream of the session's events and, where the rig's phases are absolute, a
// pose stream (7 float32 channels per pair). `metrack stream` replays a recorded session
// in real time; record --lsl and the studio feed the same streams live (lsl_live.h).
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
  std::string prefix = "metrack";  // streams PREFIX-distances, PREFIX-events, PREFIX-poses
};

// The stream infos of a rig's results, in this order: PREFIX-distances (type
// "Distances", one float32 channel per pair labelled as the pair, unit metres, with its
// actuator and sensor; <desc> also holds the rig fingerprint, estimator and calibration
// id), PREFIX-events (type "Markers", one string channel, irregular rate) and, with
// `poses`, PREFIX-poses (type "MoCap", 7 float32 channels per pair: pose_channel_names).
// Every source_id derives from the rig fingerprint, so it stays the same for a rig
// across runs.
std::vector<lsl::StreamInfo> result_stream_infos(const Rig& rig, const SessionLayout& layout,
                                                 const LslStreamNames& names, bool poses = false);
inline constexpr std::size_t kDistancesOutlet = 0, kEventsOutlet = 1, kPosesOutlet = 2;

// A pose stream is served when some pair's phases are absolute (the rig's
// carrier_phase_deg: characterized elements, core/pipeline.h rig_phases); the pairs
// without a pose read NaN.
bool rig_has_poses(const Rig& rig);

// The pose stream's channels per pair: x, y, z (metres, the sensor's centre in the
// actuator frame, hemisphere +x) and qw, qx, qy, qz (the unit quaternion of the
// sensor's orientation in the actuator frame, qw >= 0), as the session's pose datasets
// (docs/user/formats/session-format.md).
inline constexpr int kPoseChannels = 7;
inline constexpr const char* kPoseChannelNames[kPoseChannels] = {"x", "y", "z", "qw", "qx", "qy", "qz"};

// One pair's pose sample from the session's form: position_m[3] and the 3x3 row-major
// matrix whose columns are the sensor's axes in actuator coordinates. All seven NaN
// when any input is not finite (no pose). No allocation (the live path uses it).
void pose_sample(const double* position_m, const double* sensor_axes, float* out);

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
  std::int64_t poses = 0;               // pose samples pushed (0 without a pose stream)
  std::uint64_t dropped = 0;            // refused by a full hand-over queue
  bool cancelled = false;
  std::vector<std::string> stream_names, notes;
};

// Replays the session's frames and events as the streams above (poses when the file
// has pose datasets and its rig absolute phases: values as its pose datasets). Frame k is pushed when
// the LSL clock reaches t0 + (time_s[k] + half a window) / rate and stamped
// t0 + time_s[k] / rate: the LSL time of its frame's centre (core/frame_time.h), with t0
// the LSL time the replay's first sample stands for. Throws metrack::Error naming the
// file or the socket.
StreamSessionReport stream_session(const StreamSessionOptions& options, const JobContext& ctx,
                                   const std::function<void(const std::vector<lsl::StreamInfo>&)>& started = {});

}  // namespace metrack::io
