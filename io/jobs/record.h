#pragma once
// `metrack record` (DESIGN 6) and the source choice metrack-studio shares:
// a device spec -> a Device and its rig -> the real-time engine -> an HDF5
// session. The one path for live acquisition and replay (DESIGN 2).
//
// Device specs: "sim" (the simulated rig, paced in real time unless fast),
// "portaudio" or "portaudio:NAME" (NAME a substring of the device name; the
// host API separately), "replay:FILE" (an audio file or a session's raw
// samples, as fast as possible unless real_time).
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/rig.h"
#include "io/calibration_json.h"
#include "io/device/device.h"
#include "io/engine/engine.h"
#include "io/jobs/simulate.h"
#include "io/session_h5/session_types.h"

namespace metrack::io {

struct SourceOptions {
  std::string device = "sim";
  std::string rig_path;        // required for portaudio and audio replay
  SimulateOptions simulation;  // sim: scenario, speed, seeds, imperfections
  std::string host_api;        // portaudio
  double latency_s = 0.1;      // portaudio suggested latency
  // portaudio: band-limited 6-9 kHz noise on this output (a Helmholtz coil,
  // for characterizing sensors live), at this RMS voltage.
  std::optional<int> helmholtz_output_channel;
  double helmholtz_noise_rms_v = 0.0;
  bool fast = false;                       // sim: as fast as the engine takes it
  bool real_time = false;                  // replay: at 1x
  std::string reference_path;              // replay of an audio file: its optical reference
  std::optional<double> sim_fail_after_s;  // fault injection: the sim fails after this much audio
};

struct Source {
  std::unique_ptr<Device> device;
  Rig rig;            // what the engine processes with
  std::string label;  // "sim (gait 1.0 m/s)", "portaudio:pulse", "replay:walk.h5"
  std::string path;   // the replayed file (an input of the run); empty for live sources
  // A replayed session's calibration (its /calibration_json): applied unless
  // another is given, so that the replay computes what the recording did.
  std::string calibration_json;
  // A replayed session's metadata: a re-recording keeps it.
  std::optional<SessionMetadata> replayed_metadata;
};

// Throws metrack::Error naming the problem (unknown spec, missing rig, a file
// that is no recording, a device that is not there, an option the source does
// not use: --fast for a replay, --helmholtz-output for the simulator, ...).
Source open_source(const SourceOptions& options);

struct RecordOptions {
  SourceOptions source;
  double duration_s = 0.0;  // 0 = until the source ends or cancel
  std::string out_path;     // session .h5, never overwritten, never an input
  bool raw = true;
  std::string calibration_path;
  // Empty fields are filled from a replayed session's own metadata (a
  // re-recording keeps its subject, task, operator, notes and start time).
  SessionMetadata metadata;
  double flush_interval_s = 0.5;
  std::uint64_t min_free_bytes = 64ull << 20;
};

struct RecordReport {
  std::string path;
  std::vector<std::string> warnings;  // calibration pairs missing, another rig's calibration
  std::string end_reason;
  bool failed = false;  // the device or the disk ended the session
  bool closed_cleanly = false;
  EngineStats stats;
  double duration_s = 0.0;  // audio recorded
  std::uint64_t bytes = 0;
};

// status: called about twice a second with the engine's figures; returning
// false stops the recording (Ctrl-C). The session is closed in every case.
using RecordStatus = std::function<bool(const EngineStats&, double seconds)>;
RecordReport run_record(const RecordOptions& options, const RecordStatus& status = {});

// The calibration a recording or replay applies: the file given, else the one
// the replayed session stored, else none (see resolve_calibration).
ResolvedCalibration source_calibration(const Source& source, const std::string& rig_origin,
                                       const std::string& calibration_path);

// The metadata a session recorded from `source` gets: `given`, with empty
// fields (and the start time) taken from a replayed session, and `source` set
// to the source's label.
SessionMetadata session_metadata(const Source& source, const SessionMetadata& given);

}  // namespace metrack::io
