#include "io/lsl/reference_inlet.h"

#include <cmath>
#include <limits>

#include "core/error.h"
#include "io/lsl/clock.h"
#include "io/lsl/inlet.h"
#include "io/lsl/resolver.h"

namespace metrack::lsl {

struct ReferenceInlet::State {
  std::unique_ptr<Inlet> inlet;
  RigidBodyLayout layout;
  std::vector<int> bodies;
  std::size_t max_samples = 0;
  double correction_interval_s = 5.0;
  double rate_limit_per_s = 0.0;  // samples per second of stamps
  mutable std::mutex mutex;       // guards capture
  ReferenceCapture capture;
  std::atomic<std::size_t> samples{0};
};

ReferenceInlet::ReferenceInlet(const ReferenceInletOptions& options)
    : origin_("LSL stream '" + options.stream_name + "'"), state_(std::make_unique<State>()) {
  if (options.map.empty()) throw Error(origin_ + ": --lsl-map maps no rigid body to a node");
  const Resolved found = resolve(query_for("name", options.stream_name), options.network,
                                 options.resolve_timeout_s, 1);
  if (found.streams.empty()) {
    std::string notes;
    for (const std::string& n : found.notes) notes += "; " + n;
    throw Error(origin_ + ": not found within " + std::to_string(options.resolve_timeout_s) +
                " s (metrack lsl list shows what is visible)" + notes);
  }
  state_->inlet = std::make_unique<Inlet>(found.streams.front());
  info_ = state_->inlet->info();
  origin_ = "LSL stream '" + info_.name + "' (" + info_.hostname + ", source_id '" + info_.source_id + "')";
  state_->layout = parse_rigid_body_layout(info_, origin_);
  state_->bodies = mapped_bodies(state_->layout, options.map, origin_);
  const double rate = info_.nominal_srate_hz > 0 ? info_.nominal_srate_hz : kMaxMocapRateHz;
  state_->max_samples = static_cast<std::size_t>(std::ceil(std::max(1.0, options.max_duration_s) * rate));
  state_->rate_limit_per_s = 1.5 * rate + 10.0;
  state_->correction_interval_s = options.correction_interval_s;
  ReferenceCapture& c = state_->capture;
  c.info = info_;
  c.map = options.map;
  for (std::size_t m = 0; m < options.map.size(); ++m) {
    c.track.nodes.push_back(options.map[m].second);
    c.track.positions_m.emplace_back();
    // A body without quaternion channels gets an empty orientation series (core/reference.h).
    c.track.orientations.emplace_back();
  }
  const double offset = state_->inlet->time_correction();
  c.offsets.time_s.push_back(local_clock_s());
  c.offsets.offset_s.push_back(offset);
  thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

ReferenceInlet::~ReferenceInlet() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

void ReferenceInlet::run(std::stop_token stop) {
  State& s = *state_;
  RigidBodyPoses poses;
  double offset = s.capture.offsets.offset_s.back();
  double next_correction = local_clock_s() + s.correction_interval_s;
  double last_stamp = -std::numeric_limits<double>::infinity();
  double window_start = -std::numeric_limits<double>::infinity();
  double window_count = 0;
  const auto drop = [&](const std::string& why) {
    std::lock_guard lock(s.mutex);
    s.capture.dropped = why;
  };
  try {
    while (!stop.stop_requested()) {
      if (local_clock_s() >= next_correction) {
        try {
          offset = s.inlet->time_correction(1.0);
          std::lock_guard lock(s.mutex);
          s.capture.offsets.time_s.push_back(local_clock_s());
          s.capture.offsets.offset_s.push_back(offset);
        } catch (const Error&) {
          // No answer this time: the previous offset stays in use (liblsl does the same).
        }
        next_correction = local_clock_s() + s.correction_interval_s;
      }
      const std::optional<Sample> sample = s.inlet->pull(0.1);
      if (!sample) continue;
      const double stamp = *sample->time_s;
      if (!(stamp > last_stamp))
        throw Error(origin_ + ": a time stamp (" + std::to_string(stamp) + " s) not after the previous one");
      last_stamp = stamp;
      if (stamp >= window_start + 1.0) {
        window_start = stamp;
        window_count = 0;
      }
      if (++window_count > s.rate_limit_per_s)
        throw Error(origin_ + ": more samples per second of its time stamps than its nominal rate of " +
                    std::to_string(s.capture.info.nominal_srate_hz) + " Hz allows");
      decode_rigid_bodies(s.layout, s.bodies, sample->values, poses, origin_);
      if (s.samples.load() >= s.max_samples) {
        drop(origin_ + ": the capture holds its maximum of " + std::to_string(s.max_samples) +
             " samples; later ones are not taken");
        return;
      }
      std::lock_guard lock(s.mutex);
      ReferenceCapture& c = s.capture;
      const double t = stamp + offset;
      // A new offset smaller by more than a sample period would put this sample before
      // the previous one on the local clock: it is left out (counted), never reordered.
      if (!c.track.time_s.empty() && !(t > c.track.time_s.back())) {
        ++c.skipped;
        continue;
      }
      c.track.time_s.push_back(t);
      for (std::size_t m = 0; m < poses.position_m.size(); ++m) {
        c.track.positions_m[m].push_back(poses.position_m[m]);
        if (s.layout.bodies[static_cast<std::size_t>(s.bodies[m])].has_orientation())
          c.track.orientations[m].push_back(poses.orientation[m]);
      }
      s.samples.fetch_add(1);
    }
  } catch (const Error& e) {
    drop(e.what());
  }
}

ReferenceCapture ReferenceInlet::snapshot(double since_s) const {
  std::lock_guard lock(state_->mutex);
  const ReferenceCapture& c = state_->capture;
  if (since_s <= -1e299) return c;
  ReferenceCapture out;
  out.info = c.info;
  out.map = c.map;
  out.offsets = c.offsets;
  out.dropped = c.dropped;
  out.track.nodes = c.track.nodes;
  std::size_t first = 0;
  while (first < c.track.time_s.size() && c.track.time_s[first] < since_s) ++first;
  out.track.time_s.assign(c.track.time_s.begin() + static_cast<long>(first), c.track.time_s.end());
  for (std::size_t m = 0; m < c.track.nodes.size(); ++m) {
    const auto& p = c.track.positions_m[m];
    out.track.positions_m.emplace_back(p.begin() + static_cast<long>(first), p.end());
    const auto& q = c.track.orientations[m];
    out.track.orientations.emplace_back(q.empty() ? q.end() : q.begin() + static_cast<long>(first), q.end());
  }
  return out;
}

ReferenceCapture ReferenceInlet::finish() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
  return snapshot();
}

std::size_t ReferenceInlet::samples() const { return state_->samples.load(); }

}  // namespace metrack::lsl
