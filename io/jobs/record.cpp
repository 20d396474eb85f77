#include "io/jobs/record.h"

#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <thread>

#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "core/live/coil_monitor.h"
#include "io/acquisition/acquisition.h"
#include "io/jobs/lsl_reference.h"
#include "io/lsl/clock.h"
#include "io/output_file.h"

namespace metrack::io {

namespace {

// The studio's coil alarm (core/live/coil_monitor.h) for the command line:
// each start and end of a coil's alarm becomes a line (told at once and
// marked in the session as an event, and on the LSL events stream when streaming),
// and a summary per coil at the end.
class CoilAlarms {
 public:
  explicit CoilAlarms(const Rig& rig)
      : rig_(rig), monitor_(rig), in_alarm_(rig.coil_count(), 0), alarm_frames_(rig.coil_count(), 0),
        last_state_(rig.coil_count(), live::CoilState::kOk) {}

  void push(const FrameResult& r, Engine& engine, const std::function<void(const std::string&)>& tell,
            LiveLslStreams* lsl) {
    if (!r.window_full || r.time_s < live::kCoilStartupS) return;
    monitor_.push(r);
    ++frames_;
    for (int c = 0; c < monitor_.coil_count(); ++c) {
      const live::CoilReading& reading = monitor_.reading(c);
      const bool alarm = reading.alarm();
      if (alarm) {
        ++alarm_frames_[static_cast<std::size_t>(c)];
        last_state_[static_cast<std::size_t>(c)] = reading.state;
      }
      if (alarm == (in_alarm_[static_cast<std::size_t>(c)] != 0)) continue;
      in_alarm_[static_cast<std::size_t>(c)] = alarm;
      char at[32];
      std::snprintf(at, sizeof at, "%.2f s: ", r.time_s);
      const std::string line = std::string(at) +
                               (alarm ? "coil alarm: " + where(c) + ": " + monitor_.describe(c)
                                      : "coil " + where(c) + " back to normal: " + monitor_.describe(c));
      const std::string label = line.substr(std::string(at).size());
      const double t = engine.add_event(label);
      if (lsl) lsl->push_event(t, label);
      if (tell) tell(line);
    }
  }

  std::vector<std::string> summary() const {
    std::vector<std::string> out;
    for (int c = 0; c < monitor_.coil_count(); ++c) {
      const std::int64_t n = alarm_frames_[static_cast<std::size_t>(c)];
      if (n == 0) continue;
      out.push_back("coil " + where(c) + ": in alarm in " + std::to_string(n) + " of " +
                    std::to_string(frames_) + " frames (" +
                    (last_state_[static_cast<std::size_t>(c)] == live::CoilState::kSilent
                         ? "open or silent"
                         : "off its nominal current") +
                    ")");
    }
    return out;
  }

 private:
  // "A0.x (output 0, shunt input 12)"
  std::string where(int c) const {
    const Coil& coil = rig_.actuators[static_cast<std::size_t>(c / 3)].coils[static_cast<std::size_t>(c % 3)];
    return monitor_.coil_name(c) + " (output " + std::to_string(coil.output_channel) +
           ", shunt input " + std::to_string(coil.current_channel) + ")";
  }

  const Rig& rig_;
  live::CoilMonitor monitor_;
  std::vector<char> in_alarm_;
  std::vector<std::int64_t> alarm_frames_;
  std::vector<live::CoilState> last_state_;
  std::int64_t frames_ = 0;
};

}  // namespace

RecordReport run_record(const RecordOptions& o, const RecordStatus& status) {
  if (o.out_path.empty()) throw Error("record: --out is required");
  if (!(o.duration_s >= 0.0) || !std::isfinite(o.duration_s))
    throw Error("--duration must be a non-negative number of seconds");
  // A bad --out is refused before a device is opened.
  check_output_path(
      o.out_path,
      {o.source.replay_path, o.source.rig_path, o.source.reference_path, o.calibration_path}, false,
      FileKind::kSession, "--out");
  Acquisition acquisition;
  acquisition.open(o.source, o.calibration_path);
  if (!o.estimator.empty()) acquisition.set_estimator(estimator::parse_estimator(o.estimator));
  RecordReport r;
  r.warnings = acquisition.calibration().warnings;
  if (!acquisition.calibration().rig_mismatch.empty())
    r.warnings.push_back(acquisition.calibration().rig_mismatch);
  // LSL streams, a second consumer of the polled results (io/jobs/lsl_live.h), served
  // before the recording starts so that a consumer may connect first.
  const std::unique_ptr<LiveLslStreams> lsl =
      o.lsl ? std::make_unique<LiveLslStreams>(acquisition.source().rig,
                                               estimator::estimator_name(acquisition.estimator()),
                                               acquisition.calibration().text, *o.lsl)
            : nullptr;
  if (lsl && o.lsl->wait_for_consumer_s > 0) {
    const double until = lsl::local_clock_s() + o.lsl->wait_for_consumer_s;
    // The status callback (Ctrl-C) twice a second, as while recording.
    for (int k = 1; lsl->consumers() == 0 && lsl::local_clock_s() < until; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (status && k % 50 == 0 && !status(EngineStats{}, 0.0)) break;
    }
  }
  RecordingRequest request;
  request.path = o.out_path;
  request.metadata = o.metadata;
  request.raw = o.raw;
  request.all_channels = o.all_channels;
  request.duration_s = o.duration_s;
  request.flush_interval_s = o.flush_interval_s;
  request.min_free_bytes = o.min_free_bytes;
  // The reference stream is resolved and checked before the recording starts.
  const std::unique_ptr<LslReferenceRecorder> reference =
      o.lsl_reference ? std::make_unique<LslReferenceRecorder>(*o.lsl_reference, acquisition.source().rig)
                      : nullptr;
  acquisition.start_recording(request);

  const Rig& rig = acquisition.source().rig;
  const auto seconds = [&](std::int64_t frames) {
    return static_cast<double>(frames) * rig.frame_size / rig.sample_rate_hz;
  };
  Engine& engine = *acquisition.engine();
  CoilAlarms alarms(rig);
  // Coils switched off for a Helmholtz sweep are silent by choice: no alarm.
  const auto& stimulus = acquisition.source().stimulus;
  const bool coils_driven = !stimulus || stimulus->coils_driven;
  r.stimulus = stimulus;
  if (lsl) lsl->mark_start("session start: " + std::filesystem::path(o.out_path).filename().string());
  const auto poll = [&] {
    engine.poll_results([&](const FrameResult& fr, const std::vector<double>&) {
      if (coils_driven) alarms.push(fr, engine, o.on_alarm, lsl.get());
      if (lsl) lsl->push_result(fr);
      if (reference) reference->push_result(fr);
    });
  };
  auto last = std::chrono::steady_clock::now();
  // Streaming, the results go out within 5 ms of the engine's (docs/results/lsl.md);
  // else ten polls a second are plenty (the engine keeps 64 results, 0.68 s).
  const auto poll_interval = std::chrono::milliseconds(lsl ? 5 : 100);
  while (!engine.wait_stopped(poll_interval)) {
    poll();
    const auto now = std::chrono::steady_clock::now();
    if (status && now - last >= std::chrono::milliseconds(500)) {
      last = now;
      const EngineStats st = engine.stats();
      if (!status(st, seconds(st.frames_in))) break;  // Ctrl-C
    }
  }
  poll();
  acquisition.stop();  // closes the session in every case
  r.coil_alarms = alarms.summary();
  const RecordingSummary& s = *acquisition.last_recording();
  if (lsl) {
    lsl->mark_stop("session stop: " + s.end_reason, s.frames);
    r.lsl_dropped = lsl->dropped();
    r.lsl_notes = lsl->take_notes();
  }
  r.path = s.path;
  r.stats = engine.stats();
  r.failed = s.failed;
  r.end_reason = s.end_reason;
  r.closed_cleanly = s.closed_cleanly;
  r.created = s.created;
  if (!r.created) {
    std::error_code ec;
    r.error = std::filesystem::exists(std::filesystem::symlink_status(o.out_path, ec))
                  ? o.out_path +
                        ": exists: another program created it after metrack checked the name; "
                        "this recording wrote nothing to it (metrack never overwrites a "
                        "recording: choose another name)"
                  : o.out_path + ": this recording wrote nothing: " + s.close_error;
  }
  if (reference && r.created) {
    try {
      r.reference_notes = reference->store(r.path, r.warnings);
    } catch (const Error& e) {
      r.warnings.push_back(std::string("reference: not stored: ") + e.what());
    }
  }
  r.device = s.device;
  r.frames = s.frames;
  r.duration_s = s.duration_s;
  r.bytes = s.bytes;
  if (status) status(r.stats, r.duration_s);
  return r;
}

}  // namespace metrack::io
