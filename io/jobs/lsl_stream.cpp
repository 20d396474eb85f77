#include "io/jobs/lsl_stream.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include <Eigen/Geometry>

#include "core/error.h"
#include "core/pipeline.h"
#include "core/rig.h"
#include "io/lsl/clock.h"
#include "io/record/session_replay.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {
namespace {

constexpr std::int64_t kReadFrames = 1024;  // frames read from the file at a time

void sleep_until_lsl(double when_s, const JobContext& ctx) {
  while (!ctx.stop_requested()) {
    const double left = when_s - lsl::local_clock_s();
    if (left <= 0) return;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(left, 0.05)));
  }
}

}  // namespace

std::string calibration_id(const std::string& calibration_json) {
  if (calibration_json.empty()) return "none";
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64, as rig_fingerprint
  for (unsigned char c : calibration_json) h = (h ^ c) * 1099511628211ULL;
  char text[32];
  std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return text;
}

bool rig_has_poses(const Rig& rig) {
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t s = 0; s < rig.sensors.size(); ++s)
      if (rig_phases(rig, static_cast<int>(a), static_cast<int>(s))) return true;
  return false;
}

void pose_sample(const double* position_m, const double* sensor_axes, float* out) {
  bool finite = true;
  for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(position_m[k]);
  for (int k = 0; k < 9; ++k) finite = finite && std::isfinite(sensor_axes[k]);
  if (!finite) {
    std::fill(out, out + kPoseChannels, NAN);
    return;
  }
  // Row-major in memory: the matrix that takes sensor coordinates to actuator ones.
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> axes(sensor_axes);
  const Eigen::Matrix3d m = axes;
  Eigen::Quaterniond q(m);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // q and -q are one rotation: the one with qw >= 0
  for (int k = 0; k < 3; ++k) out[k] = static_cast<float>(position_m[k]);
  out[3] = static_cast<float>(q.w());
  out[4] = static_cast<float>(q.x());
  out[5] = static_cast<float>(q.y());
  out[6] = static_cast<float>(q.z());
}

std::vector<lsl::StreamInfo> result_stream_infos(const Rig& rig, const SessionLayout& layout,
                                                 const LslStreamNames& names, bool poses) {
  const std::string fingerprint = rig_fingerprint(rig);
  lsl::StreamInfo d;
  d.name = names.prefix + "-distances";
  d.type = "Distances";
  d.channel_count = layout.pairs();
  d.nominal_srate_hz = layout.sample_rate_hz / layout.frame_size;
  d.format = lsl::ChannelFormat::kFloat32;
  d.source_id = "metrack-distances-" + fingerprint;
  for (const std::string& pair : layout.pair_names) {
    const std::size_t dash = pair.find('-');
    d.channels.push_back({pair, "metres", "Distance",
                          {{"actuator", pair.substr(0, dash)},
                           {"sensor", dash == std::string::npos ? "" : pair.substr(dash + 1)}}});
  }
  d.desc_fields = {{"manufacturer", "metrack"},
                   {"rig_fingerprint", fingerprint},
                   {"rig_id", rig.rig_id},
                   {"estimator", layout.estimator},
                   {"calibration_id", calibration_id(layout.calibration_json)},
                   {"invalid_value", "NaN"},
                   {"time_stamp", "LSL clock at the frame's centre (mean sample time of its window)"}};
  lsl::StreamInfo e;
  e.name = names.prefix + "-events";
  e.type = "Markers";
  e.channel_count = 1;
  e.nominal_srate_hz = 0.0;
  e.format = lsl::ChannelFormat::kString;
  e.source_id = "metrack-events-" + fingerprint;
  e.channels = {{"event", "", "Marker", {}}};
  e.desc_fields = {{"manufacturer", "metrack"}, {"rig_fingerprint", fingerprint}};
  if (!poses) return {d, e};
  // XDF's MoCap conventions: a label, unit and type per channel, the object it belongs to.
  lsl::StreamInfo m;
  m.name = names.prefix + "-poses";
  m.type = "MoCap";
  m.channel_count = kPoseChannels * layout.pairs();
  m.nominal_srate_hz = d.nominal_srate_hz;
  m.format = lsl::ChannelFormat::kFloat32;
  m.source_id = "metrack-poses-" + fingerprint;
  for (const std::string& pair : layout.pair_names) {
    const std::size_t dash = pair.find('-');
    for (int k = 0; k < kPoseChannels; ++k)
      m.channels.push_back({pair + "." + kPoseChannelNames[k], k < 3 ? "metres" : "normalized",
                            k < 3 ? std::string("Position") + static_cast<char>('X' + k)
                                  : std::string("Orientation") + static_cast<char>(k == 3 ? 'W' : 'X' + k - 4),
                            {{"object", pair},
                             {"actuator", pair.substr(0, dash)},
                             {"sensor", dash == std::string::npos ? "" : pair.substr(dash + 1)}}});
  }
  m.desc_fields = {{"manufacturer", "metrack"},
                   {"rig_fingerprint", fingerprint},
                   {"rig_id", rig.rig_id},
                   {"estimator", layout.estimator},
                   {"calibration_id", calibration_id(layout.calibration_json)},
                   {"invalid_value", "NaN"},
                   {"frame", "actuator: the sensor's centre (hemisphere +x) and orientation in the actuator's frame"},
                   {"quaternion", "w x y z, unit, w >= 0: rotates sensor coordinates into actuator coordinates"},
                   {"time_stamp", "LSL clock at the frame's centre (mean sample time of its window)"}};
  return {d, e, m};
}

StreamSessionReport stream_session(const StreamSessionOptions& options, const JobContext& ctx,
                                   const std::function<void(const std::vector<lsl::StreamInfo>&)>& started) {
  if (!(options.rate > 0.0 && options.rate <= 100.0))
    throw Error("stream: --rate must lie in (0, 100], not " + std::to_string(options.rate));
  const SessionReader reader(options.session_path);
  const Rig rig = session_rig(reader);
  const std::vector<SessionEvent> events = reader.read_events();
  const bool poses = reader.has_pose() && rig_has_poses(rig);
  lsl::Server server(result_stream_infos(rig, reader.layout(), options.names, poses), options.network);
  StreamSessionReport report;
  std::vector<lsl::StreamInfo> served;
  for (std::size_t k = 0; k < server.size(); ++k) {
    served.push_back(server.outlet(k).info());
    report.stream_names.push_back(served.back().name);
  }
  if (started) started(served);
  if (options.wait_for_consumer_s > 0) {
    const double until = lsl::local_clock_s() + options.wait_for_consumer_s;
    while (server.outlet(0).consumers() == 0 && lsl::local_clock_s() < until && !ctx.stop_requested())
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  lsl::Outlet& distances = server.outlet(kDistancesOutlet);
  lsl::Outlet& markers = server.outlet(kEventsOutlet);
  lsl::Outlet* pose_outlet = poses ? &server.outlet(kPosesOutlet) : nullptr;
  const int pairs = reader.layout().pairs();
  const double half_window_s = (rig.matched_filter_length + 1) / 2.0 / rig.sample_rate_hz;
  const double t0 = lsl::local_clock_s() + 0.05;  // LSL time of the recording's sample 0
  std::vector<float> values(static_cast<std::size_t>(pairs));
  std::vector<float> pose_values(static_cast<std::size_t>(kPoseChannels * pairs));
  std::size_t next_event = 0;
  const std::int64_t frames = reader.frame_count();
  for (std::int64_t first = 0; first < frames && !ctx.stop_requested(); first += kReadFrames) {
    const SessionWindow w = reader.read_frames(first, kReadFrames);
    const SessionPoseWindow pw = poses ? reader.read_poses(first, kReadFrames) : SessionPoseWindow{};
    for (std::size_t k = 0; k < w.time_s.size() && !ctx.stop_requested(); ++k) {
      const double t = w.time_s[k];
      for (; next_event < events.size() && events[next_event].time_s <= t + half_window_s; ++next_event) {
        const double at = t0 + events[next_event].time_s / options.rate;
        sleep_until_lsl(at, ctx);
        report.events += markers.push({events[next_event].label}, at);
      }
      sleep_until_lsl(t0 + (t + half_window_s) / options.rate, ctx);
      for (int p = 0; p < pairs; ++p) {
        const bool valid = w.reason[p][k] == 0 && std::isfinite(w.distance_m[p][k]);
        values[static_cast<std::size_t>(p)] = valid ? static_cast<float>(w.distance_m[p][k]) : NAN;
      }
      report.frames += distances.push(values.data(), t0 + t / options.rate);
      if (pose_outlet) {
        for (int p = 0; p < pairs; ++p)
          pose_sample(pw.position_m[p].data() + 3 * k, pw.rotation[p].data() + 9 * k,
                      pose_values.data() + kPoseChannels * p);
        report.poses += pose_outlet->push(pose_values.data(), t0 + t / options.rate);
      }
      if ((first + static_cast<std::int64_t>(k)) % 64 == 0)
        ctx.progress(static_cast<double>(first + static_cast<std::int64_t>(k)) / static_cast<double>(frames));
    }
  }
  for (; next_event < events.size() && !ctx.stop_requested(); ++next_event) {
    const double at = t0 + events[next_event].time_s / options.rate;
    sleep_until_lsl(at, ctx);
    report.events += markers.push({events[next_event].label}, at);
  }
  report.cancelled = ctx.stop_requested();
  report.dropped = distances.dropped() + markers.dropped() + (pose_outlet ? pose_outlet->dropped() : 0);
  report.notes = server.take_notes();
  return report;
}

}  // namespace metrack::io
