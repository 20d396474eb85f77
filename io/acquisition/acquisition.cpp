#include "io/acquisition/acquisition.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "io/output_file.h"

namespace metrack::io {

Acquisition::Acquisition(Options options) : opt_(options) {}

Acquisition::~Acquisition() {
  if (stopper_.joinable()) stopper_.join();
  if (engine_) engine_->stop();  // closes a recording, if any
}

void Acquisition::open(const SourceOptions& options, const std::string& calibration_path) {
  stop();
  Source opened = open_source(options);
  const std::string rig_origin = options.rig_path.empty() ? opened.label : options.rig_path;
  ResolvedCalibration cal = source_calibration(opened, rig_origin, calibration_path);
  engine_.reset();  // lets go of the old device before it is destroyed
  target_.reset();
  source_ = std::move(opened);
  options_ = options;
  calibration_ = std::move(cal);
  calibration_path_ = calibration_path;
  if (calibration_.applied() &&
      estimator_ != estimator::parse_estimator(calibration_.estimator, calibration_.origin))
    estimator_.reset();  // the calibration's own
  last_recording_.reset();
}

void Acquisition::set_estimator(estimator::Estimator e) {
  if (calibration_.applied()) {
    const auto trained = estimator::parse_estimator(calibration_.estimator, calibration_.origin);
    if (e != trained)
      throw Error(calibration_.origin + ": trained with --estimator " + calibration_.estimator +
                  ", so it is applied with that estimator, not " + estimator::estimator_name(e));
  }
  estimator_ = e;
}

estimator::Estimator Acquisition::estimator() const {
  if (estimator_) return *estimator_;
  if (calibration_.applied())
    return estimator::parse_estimator(calibration_.estimator, calibration_.origin);
  if (!source_.replayed_estimator.empty())
    return estimator::parse_estimator(source_.replayed_estimator, source_.label);
  return estimator::Estimator::kPaper;
}

bool Acquisition::running() const {
  return engine_ && engine_->running();
}

void Acquisition::start_engine(RecordTarget* target, std::int64_t max_frames) {
  if (!is_open()) throw Error("no source is open");
  EngineOptions eo;
  eo.pipeline.calibration = calibration_.pairs;
  eo.pipeline.first_sample = source_.first_sample;
  eo.raw_tap_frames = opt_.raw_tap_frames;
  eo.max_frames = max_frames;
  eo.precise = estimator() == estimator::Estimator::kPrecise;
  engine_.reset();
  engine_ = std::make_unique<Engine>(source_.rig, eo);
  engine_->start(*source_.device, target);
  was_running_ = true;
}

void Acquisition::start() {
  if (stopping()) throw Error("the source is still stopping");
  if (running()) return;
  start_engine(nullptr, 0);
}

void Acquisition::start_recording(const RecordingRequest& r) {
  if (!is_open()) throw Error("no source is open");
  if (recording()) throw Error("a recording is already running");
  if (source_.first_sample > 0)
    throw Error(source_.label +
                ": a replay started part-way cannot be recorded (a session starts at the "
                "recording's first sample); replay it from the start to record it");
  if (stopping()) throw Error("the source is still stopping");
  // Sessions are written in place and never replace anything (output_file.h).
  check_output_path(r.path,
                    {source_.path, options_.rig_path, options_.reference_path, calibration_path_},
                    false, FileKind::kSession, "session");
  if (!(r.duration_s >= 0.0) || !std::isfinite(r.duration_s))
    throw Error("--duration must be a non-negative number of seconds");
  const bool was_live = running();
  if (engine_) engine_->stop();
  was_running_ = false;
  SessionRecordOptions ro;
  ro.raw = r.raw;
  ro.all_channels = r.all_channels || options_.helmholtz_output_channel.has_value();
  ro.calibration_json = calibration_.text;
  ro.estimator = estimator::estimator_name(estimator());
  ro.stimulus = source_.stimulus;
  ro.metadata = session_metadata(source_, r.metadata);
  ro.writer.flush_interval =
      std::chrono::milliseconds(std::max<long long>(10, std::llround(1000.0 * r.flush_interval_s)));
  ro.writer.min_free_bytes = r.min_free_bytes;
  const Rig& rig = source_.rig;
  const int hint = std::max(source_.device->info().input_channels, rig.required_input_channels());
  try {
    target_ = std::make_unique<SessionRecordTarget>(r.path, rig, hint, ro);
  } catch (...) {
    if (was_live && source_.live()) start_engine(nullptr, 0);
    throw;
  }
  const std::int64_t max_frames =
      r.duration_s > 0.0 ? std::max<std::int64_t>(
                               1, std::llround(r.duration_s * rig.sample_rate_hz / rig.frame_size))
                         : 0;
  try {
    start_engine(target_.get(), max_frames);
  } catch (...) {
    target_.reset();
    throw;
  }
  record_started_ = std::chrono::steady_clock::now();
}

RecordingSummary Acquisition::finalize_recording(bool stopped_by_user) {
  RecordingSummary s;
  if (!target_) return s;
  const Rig& rig = source_.rig;
  s.path = target_->path();
  s.frames = target_->frames_in_file();  // read back from the closed file
  s.duration_s = static_cast<double>(s.frames) * rig.frame_size / rig.sample_rate_hz;
  s.closed_cleanly = target_->closed_cleanly();
  s.close_error = target_->close_error();
  const EngineStatus es = engine_ ? engine_->status() : EngineStatus{};
  s.failed = es.state == EngineState::kFailed;
  s.end_reason = !target_->end_reason().empty() ? target_->end_reason()
                 : stopped_by_user              ? std::string("stopped")
                                                : es.message;
  s.created = target_->created();
  if (engine_) s.device = engine_->device_health();  // the device has stopped: final counts
  if (!s.created) {
    s.close_error = target_->create_error();
    s.end_reason = "nothing recorded: " + s.close_error;
  }
  target_.reset();
  std::error_code ec;
  s.bytes = s.created ? std::filesystem::file_size(s.path, ec) : 0;
  if (ec) s.bytes = 0;
  last_recording_ = s;
  return s;
}

RecordingSummary Acquisition::stop_recording() {
  if (!recording()) return {};
  if (stopper_.joinable()) stopper_.join();
  engine_->stop();  // returns once the writer closed the session
  was_running_ = false;
  RecordingSummary s = finalize_recording(true);
  if (source_.live()) start_engine(nullptr, 0);
  return s;
}

void Acquisition::stop() {
  if (stopper_.joinable()) stopper_.join();
  if (engine_) engine_->stop();
  was_running_ = false;
  if (recording()) finalize_recording(true);
}

void Acquisition::request_stop() {
  // Nothing running: nothing to stop, and no kStopped to report later (an
  // engine that ended by itself is reported by poll() as kEnded or kFailed).
  if (!running() || stopper_.joinable()) return;
  Engine* engine = engine_.get();
  stop_done_ = false;
  stopper_ = std::thread([this, engine] {
    engine->stop();
    stop_done_ = true;
  });
}

AcquisitionEvent Acquisition::poll() {
  AcquisitionEvent ev;
  if (stopper_.joinable()) {
    if (!stop_done_) return ev;  // still fading out / flushing
    stopper_.join();
    was_running_ = false;
    ev.kind = AcquisitionEvent::Kind::kStopped;
    if (recording()) ev.recording = finalize_recording(true);
    return ev;
  }
  if (!was_running_ || !engine_ || engine_->running()) return ev;
  // Stopped by itself: the end of a replay, a failed device, a full disk.
  was_running_ = false;
  const EngineStatus st = engine_->status();
  ev.kind = st.state == EngineState::kFailed ? AcquisitionEvent::Kind::kFailed
                                             : AcquisitionEvent::Kind::kEnded;
  ev.message = st.message;
  if (recording()) ev.recording = finalize_recording(false);
  return ev;
}

}  // namespace metrack::io
