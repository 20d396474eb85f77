#pragma once
// Acquisition: one source, the real-time engine and, when recording, an HDF5
// session. The one acquisition path of metrack: `metrack record` and every
// studio workspace drive this class (docs/dev/architecture.md#data-flow), so both open sources,
// apply calibrations, start and finalize recordings the same way.
//
// Lifecycle [one control thread, e.g. the GUI's; nothing here is Qt]:
//   Acquisition()                         idle
//   open(options, calibration_path)       opens the source and resolves its calibration
//                                         (throws metrack::Error; the previous source, if
//                                         any, is let go first) -> opened, not running
//   start()                               the engine runs without a recording
//   start_recording(request)              the engine restarts with a session target: the
//                                         session starts at sample 0 with fresh pipeline
//                                         state, so its replay reproduces it. Throws if the
//                                         target cannot be made (a live source then runs on
//                                         without one)
//   stop_recording()                      closes the session (summary: last_recording());
//                                         a live source runs on without one
//   stop()                                blocks until the engine stopped and any session
//                                         is closed (carriers fade out, the writer fsyncs)
//   request_stop()                        the same on a thread of its own: the caller polls
//                                         poll() and is never blocked (the GUI)
//   poll()                                call a few times a second: finishes an asynchronous
//                                         stop, and notices an engine that stopped by itself
//                                         (end of a replay, a failed device, a full disk):
//                                         closes its session and says why
// While running, engine() gives poll_results(), poll_raw(), stats(), add_event().
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/estimator/field_smoother.h"
#include "io/acquisition/source.h"
#include "io/engine/engine.h"
#include "io/record/session_record.h"

namespace metrack::io {

struct RecordingRequest {
  std::string path;  // a new .h5 (never replaces a file, never an input of the source)
  SessionMetadata metadata;
  bool raw = true;
  // Store every device channel (default: the rig's, stored_input_channels;
  // a Helmholtz sweep always stores every one: its reference magnetometer
  // sits on an input the rig does not name).
  bool all_channels = false;
  double duration_s = 0.0;  // > 0: stop after exactly round(duration x frame rate) frames
  double flush_interval_s = 0.5;
  std::uint64_t min_free_bytes = 64ull << 20;
};

// What a closed recording holds and why it ended.
struct RecordingSummary {
  std::string path;
  std::int64_t frames = 0;  // the rows the closed file holds (read back)
  double duration_s = 0.0;
  std::uint64_t bytes = 0;
  std::string end_reason;  // "user stop", "duration reached", "disk full: ...", a device's message
  bool closed_cleanly = false;
  std::string close_error;  // why not, if not
  bool failed = false;      // the device or the disk ended it, not the user
  // False when the recording could not create its file (a file of that name
  // appeared after the name was checked): it wrote nothing, bytes is 0 and
  // close_error says why; the file there is someone else's.
  bool created = false;
  // What the device said about the run (latency, lost blocks), as stored in
  // the session's /device group.
  DeviceHealth device;
};

// What poll() noticed.
struct AcquisitionEvent {
  enum class Kind { kNone, kStopped, kEnded, kFailed } kind = Kind::kNone;
  std::string message;
  std::optional<RecordingSummary> recording;  // the session it closed, if one was open
};

class Acquisition {
 public:
  struct Options {
    int raw_tap_frames = 0;  // EngineOptions::raw_tap_frames (the studio's spectra)
  };
  Acquisition() : Acquisition(Options{}) {}
  explicit Acquisition(Options options);
  ~Acquisition();
  Acquisition(const Acquisition&) = delete;
  Acquisition& operator=(const Acquisition&) = delete;

  // Opens `options`' source with the calibration `calibration_path` (or, for a
  // replayed session, its own); warnings and a rig mismatch are in
  // calibration(). Stops and lets go of a previous source first.
  void open(const SourceOptions& options, const std::string& calibration_path);
  bool is_open() const { return source_.device != nullptr; }
  void start();
  void start_recording(const RecordingRequest& request);
  RecordingSummary stop_recording();
  void stop();
  void request_stop();
  AcquisitionEvent poll();

  // The estimator of the results (and of a recording's per-frame rows) from
  // the next start on: the one chosen, else the calibration's, else a
  // replayed session's, else paper. A calibration trained with an
  // estimator is always applied with it, so choosing the other one while it
  // is applied throws (and opening one resets the choice to its estimator).
  void set_estimator(estimator::Estimator e);
  estimator::Estimator estimator() const;

  bool running() const;
  bool recording() const { return target_ != nullptr; }
  bool stopping() const { return stopper_.joinable(); }

  const Source& source() const { return source_; }
  Source& source() { return source_; }
  const SourceOptions& source_options() const { return options_; }
  const ResolvedCalibration& calibration() const { return calibration_; }
  Engine* engine() { return engine_.get(); }
  const Engine* engine() const { return engine_.get(); }
  // The open session (path, frames and bytes so far) while recording.
  const SessionRecordTarget* target() const { return target_.get(); }
  std::chrono::steady_clock::time_point recording_started() const { return record_started_; }
  const std::optional<RecordingSummary>& last_recording() const { return last_recording_; }

 private:
  void start_engine(RecordTarget* target, std::int64_t max_frames);
  RecordingSummary finalize_recording(bool stopped_by_user);

  Options opt_;
  SourceOptions options_;
  ResolvedCalibration calibration_;
  // Order matters: the engine stops (and lets go of device and target)
  // before either is destroyed.
  Source source_;
  std::unique_ptr<SessionRecordTarget> target_;
  std::unique_ptr<Engine> engine_;
  std::optional<estimator::Estimator> estimator_;  // chosen; else the calibration's, else paper
  std::string calibration_path_;  // the file given, if any (an input of every recording)
  std::thread stopper_;           // an asynchronous stop in progress
  std::atomic<bool> stop_done_{false};
  bool was_running_ = false;
  std::chrono::steady_clock::time_point record_started_{};
  std::optional<RecordingSummary> last_recording_;
};

}  // namespace metrack::io
