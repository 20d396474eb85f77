#include "io/jobs/record.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "io/audio_file.h"
#include "io/calibration_json.h"
#include "io/device/portaudio_device.h"
#include "io/device/replay_device.h"
#include "io/device/sim_device.h"
#include "io/input_file.h"
#include "io/output_file.h"
#include "io/record/session_record.h"
#include "io/record/session_replay.h"
#include "io/reference_tsv.h"
#include "io/rig_json.h"

namespace metrack::io {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// An option that the chosen source would ignore is an error: a user who gives
// it expects it to do something.
void refuse_unused(const SourceOptions& o, bool portaudio, bool replay, bool audio_replay) {
  const std::string dev = "--device " + o.device;
  if (o.fast && !(o.device == "sim"))
    throw Error(dev +
                ": --fast applies to --device sim (a replay runs as fast as possible already)");
  if (o.real_time && !replay) throw Error(dev + ": --real-time applies to a replay");
  if (o.helmholtz_output_channel && !portaudio)
    throw Error(dev + ": --helmholtz-output applies to an audio interface (--device portaudio)");
  if (o.helmholtz_noise_rms_v != 0.0 && !o.helmholtz_output_channel)
    throw Error("--helmholtz-noise-rms needs --helmholtz-output");
  if (!o.host_api.empty() && !portaudio)
    throw Error(dev + ": --host-api applies to an audio interface (--device portaudio)");
  if (!o.reference_path.empty() && !audio_replay)
    throw Error(dev + ": --reference applies to the replay of an audio file" +
                (replay ? std::string(" (a session replays the reference it recorded)") : ""));
}

Source open_sim(const SourceOptions& o) {
  refuse_unused(o, false, false, false);
  SimDeviceOptions d;
  d.simulation = simulation_config(o.simulation);
  d.real_time = !o.fast;
  if (o.sim_fail_after_s)
    d.fail_after = std::llround(*o.sim_fail_after_s * d.simulation.rig.sample_rate_hz);
  auto device = std::make_unique<SimDevice>(d);
  Source s;
  s.rig = o.rig_path.empty() ? device->rig() : read_rig_file(o.rig_path);
  std::ostringstream label;
  label << "sim (" << o.simulation.scenario;
  if (o.simulation.scenario == "gait") label << " " << o.simulation.speed_m_per_s << " m/s";
  label << ", seed " << o.simulation.seed << ", rig seed " << o.simulation.rig_seed << ")";
  s.label = label.str();
  s.device = std::move(device);
  return s;
}

Source open_portaudio(const SourceOptions& o, const std::string& name) {
  if (o.rig_path.empty())
    throw Error("--device " + o.device +
                ": an audio interface needs --rig (which channel is which coil and element)");
  refuse_unused(o, true, false, false);
  PortAudioOptions p;
  p.host_api = o.host_api;
  p.device_name = name;
  p.suggested_latency_s = o.latency_s;
  p.helmholtz_output_channel = o.helmholtz_output_channel;
  p.helmholtz_noise_rms_v = o.helmholtz_noise_rms_v;
  Source s;
  s.rig = read_rig_file(o.rig_path);
  s.device = std::make_unique<PortAudioDevice>(p);
  s.label = "portaudio" + (name.empty() ? std::string() : ":" + name);
  return s;
}

Source open_replay(const SourceOptions& o, const std::string& path) {
  if (path.empty())
    throw Error("--device replay: give the file, e.g. replay:session.h5 or replay:raw.wav");
  const bool session = ends_with(path, ".h5") || ends_with(path, ".hdf5");
  refuse_unused(o, false, true, !session);
  check_input_file(path, session ? "session" : "recording");
  ReplayOptions r;
  r.real_time = o.real_time;
  Source s;
  s.label = "replay:" + path;
  s.path = path;
  if (session) {
    auto device = std::make_unique<SessionReplayDevice>(path, r);
    s.rig = o.rig_path.empty() ? device->rig() : read_rig_file(o.rig_path);
    s.calibration_json = device->reader().layout().calibration_json;
    s.replayed_metadata = device->reader().metadata();
    check_long_enough(device->recording_info(), path, s.rig);
    s.device = std::move(device);
    return s;
  }
  if (o.rig_path.empty())
    throw Error("--device " + o.device + ": replaying an audio file needs --rig");
  s.rig = read_rig_file(o.rig_path);
  auto device = std::make_unique<ReplayDevice>(path, r);
  check_long_enough(device->recording_info(), path, s.rig);
  if (!o.reference_path.empty()) {
    ReferenceTrack track = read_reference_tsv(o.reference_path);
    device->set_reference(std::move(track), s.rig);
  }
  s.device = std::move(device);
  return s;
}

}  // namespace

Source open_source(const SourceOptions& o) {
  const std::string& spec = o.device;
  if (spec == "sim") return open_sim(o);
  if (spec == "portaudio") return open_portaudio(o, "");
  if (spec.rfind("portaudio:", 0) == 0) return open_portaudio(o, spec.substr(10));
  if (spec.rfind("replay:", 0) == 0) return open_replay(o, spec.substr(7));
  throw Error("--device " + spec + ": unknown source (sim, portaudio[:NAME] or replay:FILE)");
}

ResolvedCalibration source_calibration(const Source& source, const std::string& rig_origin,
                                       const std::string& calibration_path) {
  return resolve_calibration(calibration_path, source.calibration_json,
                             source.label + ":/calibration_json", source.rig, rig_origin);
}

SessionMetadata session_metadata(const Source& source, const SessionMetadata& given) {
  SessionMetadata m = given;
  if (source.replayed_metadata) {
    const SessionMetadata& old = *source.replayed_metadata;
    for (auto [field, from] : {std::pair{&m.subject, &old.subject},
                               {&m.task, &old.task},
                               {&m.operator_name, &old.operator_name},
                               {&m.notes, &old.notes},
                               {&m.start_time_utc, &old.start_time_utc}})
      if (field->empty()) *field = *from;
  }
  m.source = source.label;
  return m;
}

RecordReport run_record(const RecordOptions& o, const RecordStatus& status) {
  if (o.out_path.empty()) throw Error("record: --out is required");
  if (!(o.duration_s >= 0.0) || !std::isfinite(o.duration_s))
    throw Error("--duration must be a non-negative number of seconds");
  const std::string replayed =
      o.source.device.rfind("replay:", 0) == 0 ? o.source.device.substr(7) : std::string();
  // Sessions are written in place and never replace anything (output_file.h).
  check_output_path(o.out_path,
                    {replayed, o.source.rig_path, o.source.reference_path, o.calibration_path},
                    false, FileKind::kSession, "--out");
  Source source = open_source(o.source);
  const Rig& rig = source.rig;
  EngineOptions eo;
  const ResolvedCalibration cal = source_calibration(
      source, o.source.rig_path.empty() ? source.label : o.source.rig_path, o.calibration_path);
  eo.pipeline.calibration = cal.pairs;
  RecordReport r;
  r.warnings = cal.warnings;
  if (!cal.rig_mismatch.empty()) r.warnings.push_back(cal.rig_mismatch);
  if (o.duration_s > 0.0)
    eo.max_frames =
        std::max<std::int64_t>(1, std::llround(o.duration_s * rig.sample_rate_hz / rig.frame_size));

  SessionRecordOptions ro;
  ro.raw = o.raw;
  ro.calibration_json = cal.text;
  ro.metadata = session_metadata(source, o.metadata);
  ro.writer.flush_interval =
      std::chrono::milliseconds(std::max<long long>(10, std::llround(1000.0 * o.flush_interval_s)));
  ro.writer.min_free_bytes = o.min_free_bytes;
  const int hint = std::max(source.device->info().input_channels, rig.required_input_channels());
  SessionRecordTarget target(o.out_path, rig, hint, ro);

  Engine engine(rig, eo);
  engine.start(*source.device, &target);
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  bool stopped_by_user = false;
  while (!engine.wait_stopped(std::chrono::milliseconds(100))) {
    const auto now = std::chrono::steady_clock::now();
    if (status && now - last >= std::chrono::milliseconds(500)) {
      last = now;
      const EngineStats st = engine.stats();
      if (!status(st, static_cast<double>(st.frames_in) * rig.frame_size / rig.sample_rate_hz)) {
        stopped_by_user = true;
        break;
      }
    }
  }
  engine.stop();
  r.path = o.out_path;
  r.stats = engine.stats();
  const EngineStatus es = engine.status();
  r.failed = es.state == EngineState::kFailed;
  r.end_reason = target.end_reason().empty() ? (stopped_by_user ? "stopped" : es.message)
                                             : target.end_reason();
  r.closed_cleanly = target.closed_cleanly();
  r.duration_s = static_cast<double>(r.stats.frames_in) * rig.frame_size / rig.sample_rate_hz;
  std::error_code ec;
  r.bytes = std::filesystem::file_size(o.out_path, ec);
  if (status) status(r.stats, r.duration_s);
  return r;
}

}  // namespace metrack::io
