#include "io/jobs/lsl_live.h"

#include <cmath>

#include "core/pipeline.h"
#include "core/pose.h"
#include "core/rig.h"
#include "io/lsl/clock.h"
#include "io/session_h5/session_types.h"

namespace metrack::io {
namespace {

// A live run's t0 is the earliest (seen - end / fs) over its first second of frames,
// then fixed: later stamps are exactly t0 + time_s.
constexpr double kAnchorSeconds = 1.0;

SessionLayout live_layout(const Rig& rig, const std::string& estimator, const std::string& calibration_json) {
  SessionLayout l;
  l.sample_rate_hz = rig.sample_rate_hz;
  l.frame_size = rig.frame_size;
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t s = 0; s < rig.sensors.size(); ++s)
      l.pair_names.push_back(rig.pair_name(static_cast<int>(a), static_cast<int>(s)));
  l.estimator = estimator;
  l.calibration_json = calibration_json;
  return l;
}

// The pushing thread is a control or GUI thread: it may wake the network thread, so
// that a sample leaves at once rather than at the next 2 ms poll (docs/results/lsl.md).
lsl::ServerOptions server_options() {
  lsl::ServerOptions o;
  o.wake_on_push = true;
  return o;
}

}  // namespace

LiveLslStreams::LiveLslStreams(const Rig& rig, const std::string& estimator, const std::string& calibration_json,
                               const LslLiveOptions& options)
    : server_(std::make_unique<lsl::Server>(
          result_stream_infos(rig, live_layout(rig, estimator, calibration_json), options.names, rig_has_poses(rig)),
          options.network, server_options())),
      scratch_(static_cast<std::size_t>(rig.pair_count())),
      pose_scratch_(static_cast<std::size_t>(kPoseChannels * rig.pair_count())),
      sample_rate_hz_(rig.sample_rate_hz),
      frame_size_(rig.frame_size) {
  for (std::size_t k = 0; k < server_->size(); ++k) names_.push_back(server_->outlet(k).info().name);
}

void LiveLslStreams::restart() {
  anchored_ = false;
  fixed_ = false;
}

void LiveLslStreams::push_result(const FrameResult& result) {
  if (!fixed_) {
    const double t0 = lsl::local_clock_s() - static_cast<double>(result.end) / sample_rate_hz_;
    if (!anchored_ || t0 < t0_) t0_ = t0;
    anchored_ = true;
    fixed_ = result.time_s >= kAnchorSeconds;
  }
  const double stamp = t0_ + result.time_s;
  const bool poses = has_poses();
  for (std::size_t p = 0; p < scratch_.size() && p < result.pairs.size(); ++p) {
    const PairResult& r = result.pairs[p];
    const bool valid = result.window_full && r.valid;
    scratch_[p] = valid && std::isfinite(r.distance_m) ? static_cast<float>(r.distance_m) : NAN;
    if (!poses) continue;
    // As the session stores it (io/record/session_record.cpp): hemisphere +x, the
    // sensor's axes as columns (the transpose of the paper's R), row-major.
    double position[3] = {NAN, NAN, NAN}, axes[9];
    std::fill(axes, axes + 9, NAN);
    if (valid && r.pose_valid) {
      const Eigen::Vector3d x = hemisphere_position(r.pose);
      for (int k = 0; k < 3; ++k) position[k] = x(k);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) axes[3 * i + j] = r.pose.rotation(j, i);
    }
    pose_sample(position, axes, pose_scratch_.data() + kPoseChannels * p);
  }
  (void)server_->outlet(kDistancesOutlet).push(scratch_.data(), stamp);
  if (poses) (void)server_->outlet(kPosesOutlet).push(pose_scratch_.data(), stamp);
  if (fixed_) push_pending_start();
}

void LiveLslStreams::push_event(double time_s, const std::string& label) {
  (void)server_->outlet(kEventsOutlet).push({label}, t0_ + time_s);
}

void LiveLslStreams::mark_start(const std::string& label) {
  pending_start_ = label;
  start_pending_ = true;
  if (fixed_) push_pending_start();
}

void LiveLslStreams::push_pending_start() {
  if (!start_pending_ || !anchored_) return;
  start_pending_ = false;
  push_event(0.0, pending_start_);
}

void LiveLslStreams::mark_stop(const std::string& label, std::int64_t frames) {
  push_pending_start();
  if (anchored_) push_event(static_cast<double>(frames) * frame_size_ / sample_rate_hz_, label);
  start_pending_ = false;
}

std::uint64_t LiveLslStreams::dropped() const {
  std::uint64_t n = 0;
  for (std::size_t k = 0; k < server_->size(); ++k) n += server_->outlet(k).dropped();
  return n;
}

int LiveLslStreams::consumers() const { return server_->outlet(kDistancesOutlet).consumers(); }

}  // namespace metrack::io
