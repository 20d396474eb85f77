#pragma once
// Where the samples come from (docs/dev/architecture.md#data-flow): the simulated rig, an audio
// interface through PortAudio, or the replay of a recording (an audio file or
// an HDF5 session's raw samples). One typed description and one factory, used
// by `metrack record` and metrack-studio alike.
//
// A device spec on the command line ("sim", "portaudio[:NAME]",
// "replay:FILE") is parsed once, by parse_device_spec(); nothing else looks
// at strings to tell the kinds apart.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/rig.h"
#include "io/calibration_json.h"
#include "io/device/device.h"
#include "io/simulate_options.h"
#include "io/session_h5/session_types.h"

namespace metrack::io {

class SessionReader;

enum class SourceKind {
  kSimulated,       // the simulated rig (core/sim), paced in real time unless fast
  kAudioInterface,  // PortAudio; needs a rig file
  kReplay,          // an audio file (with a rig) or a session (its own rig)
};
const char* to_string(SourceKind kind);

struct SourceOptions {
  SourceKind kind = SourceKind::kSimulated;
  std::string device_name;     // audio interface: a substring of the device name ("" = default)
  std::string replay_path;     // replay: the file
  std::string rig_path;        // required for the audio interface and an audio replay
  SimulateOptions simulation;  // simulated rig: scenario, speed, seeds, imperfections
  std::string host_api;        // audio interface
  double latency_s = 0.1;      // audio interface: suggested latency
  // Audio interface: band-limited 6-9 kHz noise on this output (a Helmholtz
  // coil, for characterizing sensors live), at this RMS voltage.
  std::optional<int> helmholtz_output_channel;
  double helmholtz_noise_rms_v = 0.0;
  // With the Helmholtz noise: keep driving the rig's coils (their carriers
  // then lie in the sweep). Default off: a sweep drives the Helmholtz coil only.
  bool coils_on = false;
  bool fast = false;           // simulated rig: as fast as the engine takes it
  bool real_time = false;      // replay: at 1x
  std::string reference_path;  // replay of an audio file: its optical reference
  // Replay: start part-way, so that frames from this time (seconds after the
  // recording's first sample) on are the ones a replay from the start gives
  // (a pre-roll before it, core/frame_time.h seek_start_sample). Unset = from
  // the start. A replay started part-way cannot be recorded.
  std::optional<double> replay_from_s;
  std::optional<double>
      sim_fail_after_s;  // fault injection: the simulator fails after this much audio

  // Whether the rig's coils are driven: not during a Helmholtz sweep unless coils_on.
  bool coils_driven() const { return !helmholtz_output_channel || coils_on; }
  // How a user would name this source: "sim", "portaudio:NAME", "replay:FILE".
  std::string spec() const;
};

// "sim", "portaudio", "portaudio:NAME", "replay:FILE" -> kind, name, path of
// `options`; throws naming the spec otherwise.
void parse_device_spec(const std::string& spec, SourceOptions& options);

struct Source {
  SourceKind kind = SourceKind::kSimulated;
  std::unique_ptr<Device> device;
  Rig rig;            // what the engine processes with
  std::string label;  // "sim (gait 1 m/s, seed 1, rig seed 1)", "portaudio:pulse", "replay:walk.h5"
  std::string path;   // the replayed file (an input of the run); empty for live sources
  // The replay's first sample (0 unless it starts part-way): the engine's
  // pipeline counts from here (PipelineOptions::first_sample).
  SampleIndex first_sample = 0;
  // A replayed session's calibration (its /calibration_json): applied unless
  // another is given, so that the replay computes what the recording did.
  std::string calibration_json;
  // A replayed session's metadata: a re-recording keeps it.
  std::optional<SessionMetadata> replayed_metadata;
  // A replayed session's estimator: a replay uses it unless told otherwise
  // (io::Acquisition::estimator), so that it reproduces the session.
  std::string replayed_estimator;
  // A replayed session's own events (time order), to show as the replay passes them.
  std::vector<SessionEvent> replayed_events;
  // What drove the coils: known for live sources and a replayed session that
  // stored it; a recording of this source stores it (/stimulus).
  std::optional<SessionStimulus> stimulus;

  // A live source keeps running between recordings; a replay ends with its file.
  bool live() const { return kind != SourceKind::kReplay; }
};

// Throws metrack::Error naming the problem (a missing rig, a file that is no
// recording, a device that is not there, an option the source does not use:
// --fast for a replay, --helmholtz-output for the simulator, ...).
Source open_source(const SourceOptions& options);

// The calibration a recording or replay applies: the file given, else the one
// the replayed session stored, else none (see resolve_calibration).
ResolvedCalibration source_calibration(const Source& source, const std::string& rig_origin,
                                       const std::string& calibration_path);

// The metadata a session recorded from `source` gets: `given`, with empty
// fields (and the start time) taken from a replayed session, and `source` set
// to the source's label.
SessionMetadata session_metadata(const Source& source, const SessionMetadata& given);

}  // namespace metrack::io
