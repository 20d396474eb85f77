#pragma once
// The real-time engine (docs/dev/architecture.md#threads-and-ownership):
//
//   device thread --on_input()--> frame pool slot --filled ring--> worker
//   worker: core::FramePipeline per frame -> result in the slot
//           -> latest results ring (GUI, polled ~30 Hz)
//           -> record ring --> writer thread (RecordTarget, e.g. HDF5)
//   slots come back: writer --recorded ring--> worker --free ring--> device thread
//
// Every ring is a lock-free single-producer single-consumer queue with its
// capacity allocated at start; the device callback takes a free slot, copies,
// and pushes, nothing else (no allocation, lock, I/O or logging). When no slot
// is free the callback drops the frame and counts an overrun; the worker then
// processes a NaN frame in its place, so the sample index (and the carrier
// phase) stays exact and the estimates of the affected windows read n/a.
//
// Lifecycle:
//   Engine(rig, options)            [control thread] allocates everything
//   start(device, record = nullptr) [control thread] opens the device (throws
//                                   on a mismatch), starts worker and writer,
//                                   starts the device
//   running                         poll_results() [one consumer thread, the GUI],
//                                   stats() and status() [any thread]
//   stop()                          [any thread but the device's; idempotent]
//                                   stops the device, drains every ring, lets
//                                   the writer close the recording, joins
//   start() again                   a new session, new pipeline state
//
// Raw tap (for live spectra, off unless options.raw_tap_frames > 0): the
// worker copies each processed frame's raw samples into a small pool of its
// own (fixed at start, no allocation) and hands it to poll_raw() through an
// SPSC ring; when the consumer is behind and no tap slot is free the frame is
// skipped for the tap only (counted in raw_tap_dropped), never for processing
// or recording.
// A device that fails or ends, or a recording that cannot go on (disk full),
// stops the engine by itself: status() then says why; the recording is closed
// cleanly with that reason.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <readerwriterqueue/readerwriterqueue.h>

#include "core/estimator/live_precise.h"
#include "core/pipeline.h"
#include "io/device/device.h"
#include "io/engine/record_target.h"

namespace metrack::io {

struct EngineOptions {
  int pool_frames = 512;       // ~5.5 s of audio at 512/48 kHz: rides out disk stalls
  int published_results = 64;  // latest results kept for the GUI
  PipelineOptions pipeline;    // input_channel_count is taken from the device
  // Stop after this many frames (a recording of a set duration); 0 = run
  // until stopped or the device ends. End reason "duration reached".
  std::int64_t max_frames = 0;
  // Raw tap: recent raw frames kept for poll_raw() (0 = no tap). ~32 frames
  // (0.34 s) ride out a GUI that polls at 30 Hz with a stall or two.
  int raw_tap_frames = 0;
  // The precise estimator, causal (core/estimator/live_precise.h): the
  // pipeline fits the amplitude slopes, and each frame's result is held
  // until its smoothing is complete, 5 frames (53 ms) later. Results, the GUI
  // and the recording then see every frame in order, that much later; a
  // stop flushes the last ones.
  bool precise = false;
};

struct EngineStats {
  std::int64_t frames_in = 0;         // frames completed by the device thread
  std::int64_t frames_processed = 0;  // by the worker (NaN stand-ins included)
  std::int64_t overruns = 0;          // frames dropped: no free slot
  std::int64_t results_dropped = 0;   // results the GUI did not take in time
  std::int64_t frames_recorded = 0;
  std::int64_t raw_tap_dropped = 0;  // raw frames the tap skipped (consumer behind)
  int pool_in_use = 0;               // slots not free (fill level of the rings)
  // Latency from a frame's last sample arriving in the callback to its result.
  double last_latency_us = 0.0;
};

enum class EngineState { kStopped, kRunning, kFailed };

struct EngineStatus {
  EngineState state = EngineState::kStopped;
  std::string message;  // why it stopped, when it stopped by itself
};

class Engine : private DeviceSink {
 public:
  Engine(const Rig& rig, EngineOptions options = {});
  ~Engine() override;
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  void start(Device& device, RecordTarget* record = nullptr);
  void stop();
  bool running() const { return state_.load() == EngineState::kRunning; }
  // Blocks until the engine stopped by itself (end of a replay, failure) or
  // the timeout passes; returns true if stopped.
  bool wait_stopped(std::chrono::milliseconds timeout);

  // Takes the results published since the last call (oldest first). One
  // consumer thread. Returns how many were delivered.
  int poll_results(const std::function<void(const FrameResult&, const std::vector<double>&)>& f);
  // Takes the raw frames tapped since the last call (oldest first): f gets
  // frame_size x channels samples, interleaved, in units of full scale, valid
  // only during the call. The consumer thread of poll_results(), never
  // concurrently with start(). Returns how many frames were delivered.
  int poll_raw(const std::function<void(const float* interleaved, int frames, int channels)>& f);
  // Marks an event in the recording (e.g. "speed change"), at the newest
  // processed frame's time now; returns that time, the one the session stores.
  double add_event(const std::string& label);

  EngineStats stats() const;
  // The device's latency and lost blocks (Device::health()) of this run;
  // empty before the first start(). Any thread.
  DeviceHealth device_health() const { return device_ ? device_->health() : DeviceHealth{}; }
  EngineStatus status() const;
  const Rig& rig() const { return rig_; }
  // Latencies of the last frames (microseconds), for the benchmark.
  std::vector<double> latency_history_us() const;

 private:
  struct Slot {
    std::vector<float> raw;  // frame_size x channels
    std::int64_t sequence = 0;
    std::int64_t arrived_ns = 0;
    FrameResult result;
    std::vector<double> reference_m;
    int gap_before = 0;  // frames dropped before this one (NaN stand-ins)
  };

  void on_input(const float* interleaved, int frames) override;
  void on_stopped(const StopReason& reason) override;
  void wait_for_space(int frames) override;

  void worker_loop();
  void writer_loop();
  void process_slot(int index);
  // Publishes slot `index`'s result (GUI) and passes it on to the recorder.
  void deliver(int index);
  // Precise: the estimator takes a frame (slot, or -1 for a NaN stand-in);
  // then the held slot whose smoothing is complete gets its values and goes on.
  void push_precise(int index);
  void finish(EngineState state, const std::string& message);
  void write_gap(int frames, SampleIndex first_end);

  Rig rig_;
  EngineOptions options_;
  Device* device_ = nullptr;
  RecordTarget* record_ = nullptr;
  int channels_ = 0;
  int frame_size_ = 0;

  std::vector<Slot> slots_;
  std::unique_ptr<FramePipeline> pipeline_;
  std::unique_ptr<estimator::LivePrecise> precise_;  // worker's, with options.precise
  std::vector<int> held_;                            // ring of slots awaiting precise values
  std::size_t held_first_ = 0, held_count_ = 0;
  std::vector<float> nan_frame_;
  FrameResult scratch_;                        // worker's: results of NaN stand-ins
  FrameResult gap_result_;                     // writer's: the rows of dropped frames
  std::atomic<std::int64_t> trailing_gap_{0};  // dropped after the last delivered frame

  moodycamel::ReaderWriterQueue<int> free_{1}, recorded_{1};
  moodycamel::BlockingReaderWriterQueue<int> filled_{1}, to_record_{1};
  // Published results for the GUI: its own small pool.
  std::vector<FrameResult> published_;
  std::vector<std::vector<double>> published_reference_;
  moodycamel::ReaderWriterQueue<int> published_free_{1}, published_ready_{1};
  // Raw tap: its own pool of frame copies (worker -> poll_raw consumer).
  std::vector<std::vector<float>> tap_;
  moodycamel::ReaderWriterQueue<int> tap_free_{1}, tap_ready_{1};
  std::atomic<std::int64_t> raw_tap_dropped_{0};
  void tap_raw(const Slot& slot);

  // Device-thread state (touched only by on_input).
  int current_ = -1;
  int filled_frames_ = 0;
  std::atomic<std::int64_t> next_sequence_{0};  // written by the device thread only

  // Worker state.
  std::int64_t expected_sequence_ = 0;
  std::vector<double> latency_ring_;
  std::size_t latency_next_ = 0;
  mutable std::mutex latency_mutex_;  // worker vs stats readers only, never the callback

  std::atomic<EngineState> state_{EngineState::kStopped};
  std::atomic<bool> stopping_{false};
  std::atomic<bool> device_ended_{false}, device_failed_{false}, record_failed_{false},
      worker_done_{false}, finishing_{false}, limit_reached_{false};
  std::atomic<std::int64_t> frames_in_{0}, frames_processed_{0}, overruns_{0}, results_dropped_{0},
      frames_recorded_{0};
  std::atomic<double> last_latency_us_{0.0};
  std::atomic<double> newest_time_s_{0.0};

  mutable std::mutex control_;  // start/stop/status, never on the audio path
  std::condition_variable stopped_cv_;
  EngineStatus status_;
  std::string end_reason_;  // guarded by reason_mutex_
  mutable std::mutex reason_mutex_;
  void set_end_reason(const std::string& r, bool only_first = false);
  std::string end_reason() const;
  bool end_reason_set_ = false;
  std::thread worker_, writer_, watchdog_;
  moodycamel::ReaderWriterQueue<std::pair<double, std::string>> events_{16};
  std::mutex events_mutex_;  // several GUI callers may add events
};

}  // namespace metrack::io
