#include "io/jobs/lsl_stream.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "core/error.h"
#include "core/pipeline.h"
#include "core/rig.h"
#include "io/lsl/clock.h"
#include "io/record/session_replay.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {
namespace {

constexpr std::int64_t kReadFrames = 1024;  // frames read from the file at a time
// A live recording's t0 is the earliest (seen - end / fs) over its first second of
// frames, then fixed: later stamps are exactly t0 + time_s.
constexpr double kAnchorSeconds = 1.0;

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

std::vector<lsl::StreamInfo> result_stream_infos(const Rig& rig, const SessionLayout& layout,
                                                 const LslStreamNames& names) {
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
  return {d, e};
}

StreamSessionReport stream_session(const StreamSessionOptions& options, const JobContext& ctx,
                                   const std::function<void(const std::vector<lsl::StreamInfo>&)>& started) {
  if (!(options.rate > 0.0 && options.rate <= 100.0))
    throw Error("stream: --rate must lie in (0, 100], not " + std::to_string(options.rate));
  const SessionReader reader(options.session_path);
  const Rig rig = session_rig(reader);
  const std::vector<SessionEvent> events = reader.read_events();
  lsl::Server server(result_stream_infos(rig, reader.layout(), options.names), options.network);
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
  lsl::Outlet& distances = server.outlet(0);
  lsl::Outlet& markers = server.outlet(1);
  const int pairs = reader.layout().pairs();
  const double half_window_s = (rig.matched_filter_length + 1) / 2.0 / rig.sample_rate_hz;
  const double t0 = lsl::local_clock_s() + 0.05;  // LSL time of the recording's sample 0
  std::vector<float> values(static_cast<std::size_t>(pairs));
  std::size_t next_event = 0;
  const std::int64_t frames = reader.frame_count();
  for (std::int64_t first = 0; first < frames && !ctx.stop_requested(); first += kReadFrames) {
    const SessionWindow w = reader.read_frames(first, kReadFrames);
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
  report.dropped = distances.dropped() + markers.dropped();
  report.notes = server.take_notes();
  return report;
}

namespace {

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

}  // namespace

LiveLslStreams::LiveLslStreams(const Rig& rig, const std::string& estimator, const std::string& calibration_json,
                               const LslLiveOptions& options)
    : server_(std::make_unique<lsl::Server>(
          result_stream_infos(rig, live_layout(rig, estimator, calibration_json), options.names), options.network)),
      scratch_(static_cast<std::size_t>(rig.pair_count())),
      sample_rate_hz_(rig.sample_rate_hz) {}

void LiveLslStreams::push_result(const FrameResult& result) {
  const double t0 = lsl::local_clock_s() - static_cast<double>(result.end) / sample_rate_hz_;
  if (!anchored_ || (t0 < t0_ && result.time_s < kAnchorSeconds)) t0_ = t0;
  anchored_ = true;
  for (std::size_t p = 0; p < scratch_.size() && p < result.pairs.size(); ++p) {
    const PairResult& r = result.pairs[p];
    scratch_[p] = result.window_full && r.valid && std::isfinite(r.distance_m) ? static_cast<float>(r.distance_m) : NAN;
  }
  (void)server_->outlet(0).push(scratch_.data(), t0_ + result.time_s);
}

void LiveLslStreams::push_event(double time_s, const std::string& label) {
  (void)server_->outlet(1).push({label}, t0_ + time_s);
}

std::uint64_t LiveLslStreams::dropped() const {
  return server_->outlet(0).dropped() + server_->outlet(1).dropped();
}

}  // namespace metrack::io
