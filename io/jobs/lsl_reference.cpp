#include "io/jobs/lsl_reference.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "core/pipeline.h"
#include "core/rig.h"
#include "io/lsl/clock.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {
namespace {

constexpr double kAnchorSeconds = 1.0;  // as LiveLslStreams

}  // namespace

void SessionClockAnchor::push(const FrameResult& result) {
  const double t0 = lsl::local_clock_s() - static_cast<double>(result.end) / sample_rate_hz_;
  if (!anchored_ || (t0 < t0_ && result.time_s < kAnchorSeconds)) t0_ = t0;
  anchored_ = true;
}

ReferenceTrack to_session_time(ReferenceTrack track, double session_start_lsl_s) {
  for (double& t : track.time_s) t -= session_start_lsl_s;
  return track;
}

std::vector<std::vector<double>> pair_reference_distances(const ReferenceTrack& track,
                                                          const std::vector<std::string>& pair_names,
                                                          const std::vector<double>& frame_times_s) {
  std::vector<std::vector<double>> out;
  for (const std::string& pair : pair_names) {
    const std::size_t dash = pair.find('-');
    const int a = dash == std::string::npos ? -1 : track.node_index(pair.substr(0, dash));
    const int s = dash == std::string::npos ? -1 : track.node_index(pair.substr(dash + 1));
    if (a < 0 || s < 0 || track.time_s.empty())
      out.emplace_back(frame_times_s.size(), std::numeric_limits<double>::quiet_NaN());
    else
      out.push_back(reference_distances(track, a, s, frame_times_s));
  }
  return out;
}

std::vector<std::string> rig_nodes(const Rig& rig) {
  std::vector<std::string> nodes;
  for (const Actuator& a : rig.actuators) nodes.push_back(a.name);
  for (const SensorNode& s : rig.sensors) nodes.push_back(s.name);
  return nodes;
}

void check_map_nodes(const lsl::RigidBodyMap& map, const Rig& rig) {
  const std::vector<std::string> nodes = rig_nodes(rig);
  bool actuator = false, sensor = false;
  for (const auto& [body, node] : map) {
    const auto it = std::find(nodes.begin(), nodes.end(), node);
    if (it == nodes.end()) {
      std::string names;
      for (const std::string& n : nodes) names += (names.empty() ? "" : ", ") + n;
      throw Error("--lsl-map: " + body + "=" + node + ": the rig has no node '" + node + "' (its nodes: " + names + ")");
    }
    (it - nodes.begin() < static_cast<long>(rig.actuators.size()) ? actuator : sensor) = true;
  }
  if (!actuator || !sensor)
    throw Error("--lsl-map " + lsl::format_rigid_body_map(map) + ": maps no " + (actuator ? "sensor" : "actuator") +
                " node, so no pair gets a reference");
}

LslReferenceRecorder::LslReferenceRecorder(const lsl::ReferenceInletOptions& options, const Rig& rig)
    : anchor_(rig.sample_rate_hz), mapping_(lsl::format_rigid_body_map(options.map)) {
  check_map_nodes(options.map, rig);
  inlet_ = std::make_unique<lsl::ReferenceInlet>(options);
}

LiveReferenceFeed::LiveReferenceFeed(const lsl::ReferenceInletOptions& options, const Rig& rig)
    : anchor_(rig.sample_rate_hz) {
  check_map_nodes(options.map, rig);
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t s = 0; s < rig.sensors.size(); ++s)
      pair_names_.push_back(rig.pair_name(static_cast<int>(a), static_cast<int>(s)));
  inlet_ = std::make_unique<lsl::ReferenceInlet>(options);
}

void LiveReferenceFeed::push(const FrameResult& r) {
  if (!r.window_full) return;
  if (r.time_s < last_time_s_) {  // the engine started again (a recording): a new clock
    anchor_ = SessionClockAnchor(anchor_.sample_rate_hz());
    pending_.clear();
  }
  last_time_s_ = r.time_s;
  anchor_.push(r);
  Pending p{r.time_s, std::vector<double>(pair_names_.size(), std::numeric_limits<double>::quiet_NaN())};
  for (std::size_t k = 0; k < p.estimate_m.size() && k < r.pairs.size(); ++k)
    if (r.pairs[k].valid) p.estimate_m[k] = r.pairs[k].distance_m;
  pending_.push_back(std::move(p));
  constexpr std::size_t kMaxPending = 1024;  // ~11 s of frames: bounded if the stream stalls
  while (pending_.size() > kMaxPending) pending_.pop_front();
}

std::vector<LiveReferenceFeed::Ready> LiveReferenceFeed::take() {
  std::vector<Ready> out;
  if (pending_.empty() || !anchor_.anchored()) return out;
  const double t0 = anchor_.session_start_lsl_s();
  // The stream's samples from a little before the oldest waiting frame (interpolation
  // needs the one before it), on the session's time.
  const ReferenceTrack track =
      to_session_time(inlet_->snapshot(t0 + pending_.front().time_s - 2 * kMaxReferenceGapS).track, t0);
  const double covered = track.time_s.empty() ? -1e300 : track.time_s.back();
  const double newest = pending_.back().time_s;
  std::vector<double> times;
  std::size_t ready = 0;
  while (ready < pending_.size() &&
         (pending_[ready].time_s <= covered || newest - pending_[ready].time_s > 1.0)) {
    times.push_back(pending_[ready].time_s);
    ++ready;
  }
  if (ready == 0) return out;
  const auto reference = pair_reference_distances(track, pair_names_, times);
  for (std::size_t f = 0; f < ready; ++f) {
    Ready r;
    r.time_s = times[f];
    for (std::size_t p = 0; p < pair_names_.size(); ++p) {
      r.reference_m.push_back(reference[p][f]);
      r.error_m.push_back(pending_[f].estimate_m[p] - reference[p][f]);
    }
    out.push_back(std::move(r));
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(ready));
  return out;
}

std::string LiveReferenceFeed::status() const {
  const lsl::ReferenceCapture c = inlet_->snapshot(1e300);  // figures only, no samples
  if (!c.dropped.empty()) return c.dropped;
  char line[256];
  std::snprintf(line, sizeof line, "%s: %zu samples, clock offset %+.3f ms", c.info.name.c_str(),
                inlet_->samples(), c.offsets.offset_s.empty() ? 0.0 : c.offsets.offset_s.back() * 1e3);
  return line;
}

std::vector<std::string> LslReferenceRecorder::store(const std::string& session_path,
                                                     std::vector<std::string>& warnings) {
  lsl::ReferenceCapture c = inlet_->finish();
  std::vector<std::string> lines;
  if (!c.dropped.empty()) warnings.push_back(c.dropped);
  if (!anchor_.anchored()) {
    warnings.push_back("reference: the recording has no frames: no LSL reference stored");
    return lines;
  }
  std::vector<double> times;
  std::vector<std::string> pairs;
  {
    const SessionReader reader(session_path);  // closed before the file is written
    times = reader.read_frames(0, reader.frame_count()).time_s;
    pairs = reader.layout().pair_names;
  }
  const double start = anchor_.session_start_lsl_s();
  SessionLslReference info;
  info.stream_name = c.info.name;
  info.source_id = c.info.source_id;
  info.hostname = c.info.hostname;
  info.uid = c.info.uid;
  info.mapping = mapping_;
  info.dropped = c.dropped;
  info.session_start_lsl_s = start;
  info.samples = static_cast<std::int64_t>(c.track.time_s.size());
  info.offset_time_s = c.offsets.time_s;
  info.offset_s = c.offsets.offset_s;
  const auto reference = pair_reference_distances(to_session_time(std::move(c.track), start),
                                                  pairs, times);
  std::int64_t with = 0;
  for (std::size_t f = 0; f < times.size(); ++f)
    for (const auto& p : reference)
      if (std::isfinite(p[f])) {
        ++with;
        break;
      }
  store_lsl_reference(session_path, reference, info);
  double lo = 0, hi = 0;
  if (!info.offset_s.empty()) {
    lo = *std::min_element(info.offset_s.begin(), info.offset_s.end());
    hi = *std::max_element(info.offset_s.begin(), info.offset_s.end());
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "reference: %lld samples from LSL stream '%s' (%s), %lld of %zu frames with a reference; "
                "clock offset %.3f to %.3f ms over %zu probes",
                static_cast<long long>(info.samples), info.stream_name.c_str(), mapping_.c_str(),
                static_cast<long long>(with), times.size(), lo * 1e3, hi * 1e3, info.offset_s.size());
  lines.emplace_back(line);
  return lines;
}

}  // namespace metrack::io
