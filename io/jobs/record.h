#pragma once
// `metrack record` (docs/user/live.md): a source -> the real-time engine -> an HDF5
// session, through io/acquisition/acquisition.h, the acquisition path the
// studio uses too (docs/dev/architecture.md#data-flow).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/acquisition/source.h"
#include "io/engine/engine.h"
#include "io/jobs/lsl_stream.h"
#include "io/lsl/reference_inlet.h"
#include "io/jobs/lsl_live.h"
#include "io/session_h5/session_types.h"

namespace metrack::io {

struct RecordOptions {
  SourceOptions source;
  double duration_s = 0.0;  // 0 = until the source ends or cancel
  std::string out_path;     // session .h5, never overwritten, never an input
  bool raw = true;
  bool all_channels = false;  // RecordingRequest::all_channels
  std::string calibration_path;
  // "paper", "precise" (the causal one: results 53 ms later), or empty: the
  // calibration's, else paper.
  std::string estimator;
  // Empty fields are filled from a replayed session's own metadata (a
  // re-recording keeps its subject, task, operator, notes and start time).
  SessionMetadata metadata;
  double flush_interval_s = 0.5;
  std::uint64_t min_free_bytes = 64ull << 20;
  // Called (on the calling thread) as each coil alarm starts and ends, with
  // one line naming the coil, its output and its shunt input, e.g.
  //   "1.25 s: coil alarm: A0.x (output 0, shunt input 12): A0.x open or silent: 0.0 mA (< 1 mA)".
  // The same lines are marked in the session as events while it records (a
  // replay as fast as possible may end first: docs/dev/decisions/0030).
  std::function<void(const std::string&)> on_alarm;
  // Also serve the distances, events (session start/stop, coil alarms) and poses as LSL
  // streams while recording (docs/user/lsl.md); off when empty.
  std::optional<LslLiveOptions> lsl;
  // Take the optical reference from a motion-capture LSL stream of rigid bodies and
  // store it in the session as its reference (io/jobs/lsl_reference.h); off when empty.
  std::optional<lsl::ReferenceInletOptions> lsl_reference;
};

// What the session file holds once closed (read back from it), which after
// a write error (a full disk) is less than the engine handled: the file is
// rolled back to its last complete flush.
struct RecordReport {
  std::string path;
  std::vector<std::string> warnings;  // calibration pairs missing, another rig's calibration
  std::string end_reason;             // as the file records it
  bool failed = false;                // the device or the disk ended the session
  bool closed_cleanly = false;        // the file says so (SessionReader::closed_cleanly)
  // False when the file could not be created because a file of that name
  // appeared after --out was checked (another `record` into the same name):
  // nothing was written to any file; `error` says so.
  bool created = false;
  std::string error;
  std::int64_t frames = 0;  // frame rows in the file
  EngineStats stats;        // the engine's figures (frames it handled, overruns)
  DeviceHealth device;      // the device's latency and lost blocks (also in /device)
  // What drove the coils (also in /stimulus); empty when not known (the
  // replay of an audio file).
  std::optional<SessionStimulus> stimulus;
  double duration_s = 0.0;  // audio in the file
  std::uint64_t bytes = 0;
  // One line per coil that was in alarm at some time (the studio's coil
  // alarm, core/live/coil_monitor.h): "coil A0.x (output 0, shunt input 12):
  // in alarm in 469 of 469 frames (open or silent)". Empty when every coil
  // was fine.
  std::vector<std::string> coil_alarms;
  // With lsl_reference: what was stored ("reference: 1875 samples from LSL stream ...").
  std::vector<std::string> reference_notes;
  // --lsl: samples the outlets' hand-over queues refused, and the network side's notes
  // (a consumer dropped for a malformed request, ...).
  std::uint64_t lsl_dropped = 0;
  std::vector<std::string> lsl_notes;
};

// status: called about twice a second with the engine's figures; returning
// false stops the recording (Ctrl-C). The session is closed in every case.
using RecordStatus = std::function<bool(const EngineStats&, double seconds)>;
RecordReport run_record(const RecordOptions& options, const RecordStatus& status = {});

}  // namespace metrack::io
