#include "io/acquisition/source.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/drive_level.h"
#include "core/error.h"
#include "core/frame_time.h"
#include "io/audio_file.h"
#include "io/device/portaudio_backend.h"
#include "io/device/replay_device.h"
#include "io/device/sim_device.h"
#include "io/input_file.h"
#include "io/record/session_replay.h"
#include "io/reference_tsv.h"
#include "io/rig_json.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// An option that the chosen source would ignore is an error: a user who gives
// it expects it to do something.
void refuse_unused(const SourceOptions& o, bool portaudio, bool replay, bool audio_replay) {
  const std::string dev = "--device " + o.spec();
  if (o.fast && o.kind != SourceKind::kSimulated)
    throw Error(dev +
                ": --fast applies to --device sim (a replay runs as fast as possible already)");
  if (o.real_time && !replay) throw Error(dev + ": --real-time applies to a replay");
  if (o.replay_from_s && !replay) throw Error(dev + ": a start time applies to a replay");
  if (o.helmholtz_output_channel && !portaudio)
    throw Error(dev + ": --helmholtz-output applies to an audio interface (--device portaudio)");
  if (o.helmholtz_noise_rms_v != 0.0 && !o.helmholtz_output_channel)
    throw Error("--helmholtz-noise-rms needs --helmholtz-output");
  if (o.coils_on && !o.helmholtz_output_channel)
    throw Error("--coils-on needs --helmholtz-output (without a sweep the coils always drive)");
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
  // The device checks this too, without knowing the file: name it here.
  if (!o.rig_path.empty() && s.rig.sample_rate_hz != device->rig().sample_rate_hz) {
    std::ostringstream m;
    m << o.rig_path << ": sample_rate_hz " << s.rig.sample_rate_hz
      << " Hz, but the simulated rig (--device sim) runs at " << device->rig().sample_rate_hz
      << " Hz";
    throw Error(m.str());
  }
  // A channel the simulator does not have: name the rig file's key (the
  // device alone could only say how many it has).
  if (!o.rig_path.empty()) {
    const int have = device->info().input_channels;
    const auto beyond = [&](const std::string& key, int channel) {
      if (channel >= have)
        throw Error(o.rig_path + ": " + key + " = " + std::to_string(channel) +
                    ": the simulated rig (--device sim) has input channels 0-" +
                    std::to_string(have - 1));
    };
    for (std::size_t a = 0; a < s.rig.actuators.size(); ++a)
      for (std::size_t j = 0; j < s.rig.actuators[a].coils.size(); ++j)
        beyond(
            "actuators[" + std::to_string(a) + "].coils[" + std::to_string(j) + "].current_channel",
            s.rig.actuators[a].coils[j].current_channel);
    for (std::size_t n = 0; n < s.rig.sensors.size(); ++n)
      for (std::size_t i = 0; i < s.rig.sensors[n].elements.size(); ++i)
        beyond(
            "sensors[" + std::to_string(n) + "].elements[" + std::to_string(i) + "].input_channel",
            s.rig.sensors[n].elements[i].input_channel);
  }
  // The check of a new rig file (docs/user/real-rig.md, step 2) catches what
  // the audio interface would refuse: a drive above the outputs' full scale.
  if (!o.rig_path.empty())
    if (const std::string clip = drive_clipping_problem(s.rig); !clip.empty())
      throw Error(o.rig_path + ": " + clip + " (an audio interface refuses this rig)");
  std::ostringstream label;
  label << "sim (" << o.simulation.scenario;
  if (o.simulation.scenario == "gait") label << " " << o.simulation.speed_m_per_s << " m/s";
  label << ", seed " << o.simulation.seed << ", rig seed " << o.simulation.rig_seed << ")";
  s.label = label.str();
  s.device = std::move(device);
  s.stimulus = SessionStimulus{};  // the simulated coils always drive
  return s;
}

Source open_portaudio(const SourceOptions& o) {
  const std::string& name = o.device_name;
  if (o.rig_path.empty())
    throw Error("--device " + o.spec() +
                ": an audio interface needs --rig (which channel is which coil and element)");
  refuse_unused(o, true, false, false);
  PortAudioOptions p;
  p.host_api = o.host_api;
  p.device_name = name;
  p.suggested_latency_s = o.latency_s;
  p.helmholtz_output_channel = o.helmholtz_output_channel;
  p.helmholtz_noise_rms_v = o.helmholtz_noise_rms_v;
  p.drive_coils = o.coils_driven();
  Source s;
  SessionStimulus stimulus;
  stimulus.coils_driven = o.coils_driven();
  stimulus.helmholtz_output_channel = o.helmholtz_output_channel.value_or(-1);
  stimulus.helmholtz_noise_rms_v = o.helmholtz_output_channel ? o.helmholtz_noise_rms_v : 0.0;
  s.stimulus = stimulus;
  s.rig = read_rig_file(o.rig_path);
  s.device = make_portaudio_device(p);
  s.label = "portaudio" + (name.empty() ? std::string() : ":" + name);
  return s;
}

Source open_replay(const SourceOptions& o) {
  const std::string& path = o.replay_path;
  if (path.empty())
    throw Error("--device replay: give the file, e.g. replay:session.h5 or replay:raw.wav");
  const bool session = ends_with(path, ".h5") || ends_with(path, ".hdf5");
  refuse_unused(o, false, true, !session);
  check_input_file(path, session ? "session" : "recording");
  ReplayOptions r;
  r.real_time = o.real_time;
  if (o.replay_from_s && !(std::isfinite(*o.replay_from_s) && *o.replay_from_s >= 0.0))
    throw Error("--device " + o.spec() + ": the start of the replay must be a time >= 0 s");
  // Where to start: on the rig's frame grid, with a pre-roll (the rig is the
  // session's own, or the one given for an audio file).
  auto first_sample = [&](const Rig& rig) {
    return o.replay_from_s ? seek_start_sample(*o.replay_from_s, rig) : SampleIndex{0};
  };
  Source s;
  s.label = "replay:" + path;
  s.path = path;
  if (session) {
    if (o.replay_from_s) {
      // The frame grid and pre-roll come from the rig the session is
      // replayed with; open once without a start to learn it.
      const SessionReader probe(path);
      const Rig rig = o.rig_path.empty() ? session_rig(probe) : read_rig_file(o.rig_path);
      r.first_sample = first_sample(rig);
    }
    auto device = std::make_unique<SessionReplayDevice>(path, r);
    s.first_sample = r.first_sample;
    s.rig = o.rig_path.empty() ? device->rig() : read_rig_file(o.rig_path);
    s.calibration_json = device->reader().layout().calibration_json;
    s.replayed_metadata = device->reader().metadata();
    s.replayed_estimator = device->reader().layout().estimator;
    s.replayed_events = device->reader().read_events();
    s.stimulus = device->reader().layout().stimulus;
    std::stable_sort(s.replayed_events.begin(), s.replayed_events.end(),
                     [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
    check_long_enough(device->recording_info(), path, s.rig);
    s.device = std::move(device);
    return s;
  }
  if (o.rig_path.empty())
    throw Error("--device " + o.spec() + ": replaying an audio file needs --rig");
  s.rig = read_rig_file(o.rig_path);
  r.first_sample = first_sample(s.rig);
  s.first_sample = r.first_sample;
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

const char* to_string(SourceKind kind) {
  switch (kind) {
    case SourceKind::kSimulated:
      return "simulated rig";
    case SourceKind::kAudioInterface:
      return "audio interface";
    case SourceKind::kReplay:
      return "replay";
  }
  return "?";
}

std::string SourceOptions::spec() const {
  switch (kind) {
    case SourceKind::kSimulated:
      return "sim";
    case SourceKind::kAudioInterface:
      return device_name.empty() ? "portaudio" : "portaudio:" + device_name;
    case SourceKind::kReplay:
      return "replay:" + replay_path;
  }
  return "?";
}

void parse_device_spec(const std::string& spec, SourceOptions& o) {
  if (spec == "sim") {
    o.kind = SourceKind::kSimulated;
  } else if (spec == "portaudio" || spec.rfind("portaudio:", 0) == 0) {
    o.kind = SourceKind::kAudioInterface;
    o.device_name = spec.size() > 10 ? spec.substr(10) : std::string();
  } else if (spec.rfind("replay:", 0) == 0) {
    o.kind = SourceKind::kReplay;
    o.replay_path = spec.substr(7);
  } else {
    throw Error("--device " + spec + ": unknown source (sim, portaudio[:NAME] or replay:FILE)");
  }
}

Source open_source(const SourceOptions& o) {
  Source s;
  switch (o.kind) {
    case SourceKind::kSimulated:
      s = open_sim(o);
      break;
    case SourceKind::kAudioInterface:
      s = open_portaudio(o);
      break;
    case SourceKind::kReplay:
      s = open_replay(o);
      break;
  }
  s.kind = o.kind;
  return s;
}

ResolvedCalibration source_calibration(const Source& source, const std::string& rig_origin,
                                       const std::string& calibration_path) {
  ResolvedCalibration cal =
      resolve_calibration(calibration_path, source.calibration_json,
                          source.label + ":/calibration_json", source.rig, rig_origin);
  return cal;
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

}  // namespace metrack::io
