#pragma once
// Bench: the characterization workbench's acquisition (paper 2.2;
// docs/dev/architecture.md#threads-and-ownership). One ME element sits in a Helmholtz coil beside a
// reference magnetometer; band-limited noise drives the coil; every sample of the two channels goes
// into the Welch averages (core/characterization/characterize.h) and, while a
// measurement is recorded, into a characterization session
// (io/session_h5/characterization_session.h). Nothing here is Qt: the studio's
// Characterize workspace and the tests drive it alike.
//
// Lossless: the device thread copies the two channels into a lock-free SPSC
// ring (8 s); a worker thread averages and records them. A ring that overflows
// (the worker starved for seconds) is counted, and the measurement's averages
// are then marked incomplete rather than silently short.
//
// Lifecycle [one control thread, e.g. the GUI's]:
//   Bench()                    idle
//   open(source, setup)        opens the device (throws metrack::Error naming the
//                              problem); the previous one is let go first
//   start(record_path)         noise on; fresh averages; with a path, a new
//                              characterization session records the raw samples
//   reset_averages()           a parameter changed: the averages start again (a
//                              recording goes on; its fit uses what follows)
//   status()                   any time: the latest snapshot (updated ~3 Hz)
//   stop()                     noise off (fade-out), every delivered sample averaged;
//                              returns the final snapshot for the fit
//   finish(transfer, fit_json) stores the fit in the session and closes it
//   poll()                     a few times a second: notices a device that failed or
//                              a replay that ended, and a clipped input with clip
//                              protection on (then stops the noise)
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <readerwriterqueue/readerwriterqueue.h>

#include "core/characterization/averaging.h"
#include "core/characterization/characterize.h"
#include "core/sim/characterization_sim.h"
#include "io/device/device.h"
#include "io/session_h5/characterization_session.h"

namespace metrack::io {

enum class BenchSourceKind {
  kSimulated,       // the simulated bench (core/sim/characterization_sim), the default
  kAudioInterface,  // PortAudio: noise out on one channel, ME and reference in
  kReplay,          // an audio file with the ME and reference channels, or a
                    // characterization session (its channels and stored setup)
};
const char* to_string(BenchSourceKind kind);

struct BenchSourceOptions {
  BenchSourceKind kind = BenchSourceKind::kSimulated;
  // Simulated: a Table A1 element ("S0-X" ... "S3-Z") or "new" (a random new
  // sensor, sim::new_sensor_scenario(seed)).
  std::string sim_element = "S0-X";
  std::uint64_t seed = 1;
  bool fast = false;  // simulated or replay: as fast as the averaging takes it
  // Audio interface.
  std::string device_name, host_api;
  int noise_output_channel = 0;
  double latency_s = 0.1;
  int input_channels = 0;  // channels to open; 0 = every channel the device has
  // Audio interface and replay: the inputs of the ME element and the reference.
  int sensor_input_channel = 0;
  int reference_input_channel = 1;
  std::string replay_path;
};

// What the operator enters on the setup panel.
struct BenchSetup {
  std::string element = "S0-X";  // a rig element, or free text for a new sensor
  double reference_sensitivity_v_per_t = 2e4;
  double sensor_full_scale_v = 1.0, reference_full_scale_v = 1.0;
  double coil_t_per_a = 5e-4;   // Helmholtz coil constant
  double driver_a_per_v = 0.1;  // coil driver transconductance
  double noise_low_hz = 6000.0, noise_high_hz = 9000.0;
  double noise_rms_v = 0.1;
  double fade_s = 0.05;
  // A clipped input sample stops the noise (the averages would be wrong).
  bool clip_protection = true;
  double segment_s = 4.0;  // Welch segment: 0.25 Hz bins, as `metrack characterize`
  std::string operator_name, notes;

  double field_rms_t() const { return noise_rms_v * driver_a_per_v * coil_t_per_a; }
};

// Throws metrack::Error naming the first impossible value.
void check_bench_setup(const BenchSetup& setup);
characterization::CharacterizerConfig characterizer_config(const BenchSetup& setup);

struct BenchStatus {
  bool running = false;
  std::string source_label;
  double seconds = 0.0;  // averaged since the last reset
  std::optional<characterization::CharacterizationSnapshot> snapshot;  // once a segment is in
  std::optional<characterization::AveragingProgress> progress;
  std::uint64_t dropped_frames = 0;  // lost to a full ring since start (0 = lossless)
  std::string recording_path;
  std::int64_t recorded_frames = 0;
  std::uint64_t generation = 0;  // increments with every new snapshot
};

struct BenchEvent {
  enum class Kind { kNone, kEnded, kFailed, kClipped } kind = Kind::kNone;
  std::string message;
};

class Bench : private DeviceSink {
 public:
  Bench();
  ~Bench() override;
  Bench(const Bench&) = delete;
  Bench& operator=(const Bench&) = delete;

  void open(const BenchSourceOptions& source, const BenchSetup& setup);
  bool opened() const { return device_ != nullptr; }
  void start(const std::string& record_path = {});
  void reset_averages();
  characterization::CharacterizationSnapshot stop();
  // Writes the fit into the session being recorded (if any) and closes it;
  // returns its path. Without a fit (cancelled, failed): close().
  std::string finish(const dsp::TransferEstimate& transfer, const std::string& fit_json);
  std::string close_recording(const std::string& end_reason);
  BenchStatus status() const;  // a copy of the snapshot (megabytes): call when generation() moved
  std::uint64_t generation() const;
  BenchEvent poll();

  bool running() const { return running_.load(); }
  // The setup in use: the one given to open(), or a replayed session's.
  const BenchSetup& setup() const { return setup_; }
  const BenchSourceOptions& source() const { return source_; }
  const std::string& source_label() const { return label_; }
  // The simulated bench's truth (tests, and the workbench's "truth" overlay).
  const sim::CharacterizationTruth* truth() const { return truth_.get(); }

 private:
  void on_input(const float* interleaved, int frames) override;
  void on_stopped(const StopReason& reason) override;
  void wait_for_space(int frames) override;
  void work();
  void publish();

  BenchSourceOptions source_;
  BenchSetup setup_;
  std::string label_;
  std::unique_ptr<Device> device_;
  std::unique_ptr<sim::CharacterizationTruth> truth_;
  int channels_ = 0, sensor_channel_ = 0, reference_channel_ = 1;

  static constexpr std::size_t kRingFrames = 48000 * 8;
  moodycamel::ReaderWriterQueue<std::array<float, 2>> ring_{kRingFrames};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<bool> running_{false}, clipped_{false};
  std::atomic<bool> device_stopping_{false};  // releases wait_for_space
  std::atomic<bool> stopping_{false};         // the worker drains the ring and ends
  std::atomic<bool> ended_{false};
  StopReason end_reason_;  // written by the device thread before ended_

  std::thread worker_;
  mutable std::mutex mutex_;  // guards what follows: the worker and the control thread
  std::unique_ptr<characterization::Characterizer> characterizer_;
  std::unique_ptr<CharacterizationSessionWriter> writer_;
  std::string recording_path_;
  BenchStatus status_;
  std::vector<float> block_;  // the worker's de-interleaved pairs
  double last_publish_s_ = -1.0;
};

}  // namespace metrack::io
