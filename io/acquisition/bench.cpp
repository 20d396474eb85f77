#include "io/acquisition/bench.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "io/device/bench_device.h"
#include "io/device/portaudio_backend.h"
#include "io/device/replay_device.h"
#include "io/session_h5/session_time.h"

namespace metrack::io {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPublishInterval_s = 1.0 / 3.0;  // the workbench's live views, ~3 Hz
constexpr double kFlushInterval_s = 0.5;          // as the acquisition sessions
constexpr std::size_t kDrainFrames = 4800;        // 0.1 s per averaging step

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void require(bool ok, const std::string& what) {
  if (!ok) throw Error("characterization setup: " + what);
}

}  // namespace

const char* to_string(BenchSourceKind kind) {
  switch (kind) {
    case BenchSourceKind::kSimulated:
      return "simulated bench";
    case BenchSourceKind::kAudioInterface:
      return "audio interface";
    case BenchSourceKind::kReplay:
      return "replay";
  }
  return "?";
}

void check_bench_setup(const BenchSetup& s) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  require(!s.element.empty(), "no element named");
  require(positive(s.reference_sensitivity_v_per_t),
          "the reference sensitivity must be positive (V/T), not " +
              std::to_string(s.reference_sensitivity_v_per_t));
  require(positive(s.sensor_full_scale_v) && positive(s.reference_full_scale_v),
          "the input full scales must be positive (V)");
  require(std::isfinite(s.coil_t_per_a) && s.coil_t_per_a >= 0.0,
          "the Helmholtz coil constant must be positive (T/A), or 0 if unknown");
  require(std::isfinite(s.driver_a_per_v) && s.driver_a_per_v >= 0.0,
          "the coil driver's transconductance must be positive (A/V), or 0 if unknown");
  require(positive(s.noise_low_hz) && s.noise_high_hz > s.noise_low_hz && s.noise_high_hz < 24000.0,
          "the noise band must be a band below 24 kHz");
  require(s.noise_low_hz <= 7300.0 && s.noise_high_hz >= 7900.0,
          "the noise band must cover the resonance range 7.3-7.9 kHz");
  require(std::isfinite(s.noise_rms_v) && s.noise_rms_v > 0.0 && s.noise_rms_v <= 1.0,
          "the noise level must be between 0 and 1 V rms");
  require(std::isfinite(s.fade_s) && s.fade_s >= 0.0 && s.fade_s <= 5.0, "the fade must be 0-5 s");
  require(positive(s.segment_s) && s.segment_s <= 60.0, "the Welch segment must be 0-60 s");
}

characterization::CharacterizerConfig characterizer_config(const BenchSetup& s) {
  characterization::CharacterizerConfig c;
  c.reference_sensitivity_v_per_t = s.reference_sensitivity_v_per_t;
  c.sensor_full_scale_v = s.sensor_full_scale_v;
  c.reference_full_scale_v = s.reference_full_scale_v;
  c.welch.segment_s = s.segment_s;
  return c;
}

Bench::Bench() {
  block_.reserve(2 * kDrainFrames);
}

Bench::~Bench() {
  if (running_) stop();
  if (writer_) close_recording("studio closed");
}

void Bench::open(const BenchSourceOptions& source, const BenchSetup& setup) {
  if (running_) stop();
  if (writer_) close_recording("source changed");
  device_.reset();
  truth_.reset();
  check_bench_setup(setup);
  source_ = source;
  setup_ = setup;
  std::unique_ptr<Device> device;
  Rig rig = bench_rig(source.sensor_input_channel, source.reference_input_channel);
  switch (source.kind) {
    case BenchSourceKind::kSimulated: {
      sim::CharacterizationScenario sc = source.sim_element == "new"
                                             ? sim::new_sensor_scenario(source.seed)
                                             : sim::table_a1_scenario(source.sim_element);
      sc.seed = source.seed;
      sc.stimulus_low_hz = setup.noise_low_hz;
      sc.stimulus_high_hz = setup.noise_high_hz;
      sc.drive_rms_v = setup.noise_rms_v;
      // An unknown coil or driver (0) on the simulated bench: its defaults.
      if (setup.coil_t_per_a > 0.0 && setup.driver_a_per_v > 0.0)
        sc.coil_t_per_v = setup.coil_t_per_a * setup.driver_a_per_v;
      sc.reference_sensitivity_v_per_t = setup.reference_sensitivity_v_per_t;
      sc.sensor_full_scale_v = setup.sensor_full_scale_v;
      sc.reference_full_scale_v = setup.reference_full_scale_v;
      BenchDeviceOptions o;
      o.scenario = sc;
      o.real_time = !source.fast;
      auto bench = std::make_unique<BenchDevice>(o);
      truth_ = std::make_unique<sim::CharacterizationTruth>(bench->truth());
      label_ = "bench:sim (" + source.sim_element + ", seed " + std::to_string(source.seed) + ")";
      rig = bench_rig(0, 1, sc.sample_rate_hz);
      channels_ = sim::CharacterizationSim::kChannels;
      sensor_channel_ = 0;
      reference_channel_ = 1;
      device = std::move(bench);
      break;
    }
    case BenchSourceKind::kAudioInterface: {
      PortAudioOptions o;
      o.device_name = source.device_name;
      o.host_api = source.host_api;
      o.suggested_latency_s = source.latency_s;
      o.input_channels = source.input_channels;
      o.helmholtz_output_channel = source.noise_output_channel;
      o.helmholtz_noise_rms_v = setup.noise_rms_v;
      o.helmholtz_noise_low_hz = setup.noise_low_hz;
      o.helmholtz_noise_high_hz = setup.noise_high_hz;
      o.fade_s = setup.fade_s;
      device = make_portaudio_device(o);
      label_ =
          "portaudio:" + (source.device_name.empty() ? std::string("default") : source.device_name);
      sensor_channel_ = source.sensor_input_channel;
      reference_channel_ = source.reference_input_channel;
      break;
    }
    case BenchSourceKind::kReplay: {
      if (source.replay_path.empty()) throw Error("replay: no file given");
      ReplayOptions o;
      o.real_time = !source.fast;
      label_ = "replay:" + std::filesystem::path(source.replay_path).filename().string();
      if (is_characterization_session(source.replay_path)) {
        // A characterization session: its two channels, and the setup it was
        // recorded with (the scaling of its samples) in place of the panel's.
        auto reader = std::make_shared<const CharacterizationSessionReader>(source.replay_path);
        const CharacterizationSetup& stored = reader->setup();
        setup_.element = stored.element;
        setup_.reference_sensitivity_v_per_t = stored.reference_sensitivity_v_per_t;
        setup_.sensor_full_scale_v = stored.sensor_full_scale_v;
        setup_.reference_full_scale_v = stored.reference_full_scale_v;
        auto next = std::make_shared<std::int64_t>(0);
        device = std::make_unique<ReplayDevice>(
            label_, 2, stored.sample_rate_hz, reader->frames(),
            [reader, next](float* out, SampleIndex frames) {
              const std::int64_t n = reader->read_raw(*next, frames, out);
              *next += n;
              return static_cast<SampleIndex>(n);
            },
            o);
        rig = bench_rig(0, 1, stored.sample_rate_hz);
        sensor_channel_ = 0;
        reference_channel_ = 1;
      } else {
        device = std::make_unique<ReplayDevice>(source.replay_path, o);
        sensor_channel_ = source.sensor_input_channel;
        reference_channel_ = source.reference_input_channel;
      }
      break;
    }
  }
  if (sensor_channel_ == reference_channel_)
    throw Error(label_ + ": the ME and the reference input are the same channel " +
                std::to_string(sensor_channel_));
  device->open(rig, *this);
  channels_ = device->info().input_channels;
  if (device->info().sample_rate_hz != 48000.0)
    throw Error(label_ + ": runs at " + std::to_string(device->info().sample_rate_hz) +
                " Hz, the workbench at 48000 Hz");
  device_ = std::move(device);
}

void Bench::start(const std::string& record_path) {
  if (!device_) throw Error("characterization: no source opened");
  if (running_) throw Error("characterization: already running");
  if (writer_) close_recording("not fitted");
  // Made here, on the control thread: FFTW plans are made on one thread.
  auto characterizer =
      std::make_unique<characterization::Characterizer>(characterizer_config(setup_));
  std::unique_ptr<CharacterizationSessionWriter> writer;
  if (!record_path.empty()) {
    CharacterizationSetup s;
    s.element = setup_.element;
    s.source = label_;
    s.sample_rate_hz = 48000.0;
    s.reference_sensitivity_v_per_t = setup_.reference_sensitivity_v_per_t;
    s.sensor_full_scale_v = setup_.sensor_full_scale_v;
    s.reference_full_scale_v = setup_.reference_full_scale_v;
    s.coil_t_per_a = setup_.coil_t_per_a;
    s.driver_a_per_v = setup_.driver_a_per_v;
    s.noise_low_hz = setup_.noise_low_hz;
    s.noise_high_hz = setup_.noise_high_hz;
    s.noise_rms_v = setup_.noise_rms_v;
    s.fade_s = setup_.fade_s;
    s.coils_driven = false;  // the bench's rig has no actuators: only the Helmholtz coil plays
    s.operator_name = setup_.operator_name;
    s.notes = setup_.notes;
    s.start_utc = session::utc_now_iso8601();
    writer = std::make_unique<CharacterizationSessionWriter>(record_path, s);
  }
  std::array<float, 2> leftover;
  while (ring_.try_dequeue(leftover)) {
  }
  {
    std::lock_guard lock(mutex_);
    characterizer_ = std::move(characterizer);
    writer_ = std::move(writer);
    recording_path_ = writer_ ? record_path : std::string();
    status_ = {};
    status_.running = true;
    status_.source_label = label_;
    status_.recording_path = recording_path_;
    last_publish_s_ = -1.0;
  }
  dropped_ = 0;
  clipped_ = false;
  ended_ = false;
  stopping_ = false;
  device_stopping_ = false;
  running_ = true;
  worker_ = std::thread([this] { work(); });
  try {
    device_->start();
  } catch (...) {
    stopping_ = true;
    worker_.join();
    running_ = false;
    throw;
  }
}

void Bench::reset_averages() {
  auto characterizer =
      std::make_unique<characterization::Characterizer>(characterizer_config(setup_));
  std::lock_guard lock(mutex_);
  characterizer_ = std::move(characterizer);
  status_.snapshot.reset();
  status_.progress.reset();
  status_.seconds = 0.0;
  ++status_.generation;
}

characterization::CharacterizationSnapshot Bench::stop() {
  if (running_) {
    device_stopping_ = true;
    device_->stop();  // the fade-out; no callback runs after this
    stopping_ = true;
    if (worker_.joinable()) worker_.join();  // drains the ring first
    running_ = false;
  } else if (worker_.joinable()) {
    stopping_ = true;
    worker_.join();
  }
  std::lock_guard lock(mutex_);
  status_.running = false;
  if (characterizer_) {
    if (writer_) writer_->flush();
    status_.snapshot = characterizer_->snapshot();
    return *status_.snapshot;
  }
  return {};
}

std::string Bench::finish(const dsp::TransferEstimate& transfer, const std::string& fit_json) {
  std::lock_guard lock(mutex_);
  if (!writer_) return {};
  writer_->finish(transfer, fit_json, "fitted");
  writer_.reset();
  std::string path = recording_path_;
  recording_path_.clear();
  return path;
}

std::string Bench::close_recording(const std::string& end_reason) {
  std::lock_guard lock(mutex_);
  if (!writer_) return {};
  writer_->close(end_reason);
  writer_.reset();
  std::string path = recording_path_;
  recording_path_.clear();
  return path;
}

BenchStatus Bench::status() const {
  std::lock_guard lock(mutex_);
  BenchStatus s = status_;
  s.dropped_frames = dropped_.load();
  return s;
}

std::uint64_t Bench::generation() const {
  std::lock_guard lock(mutex_);
  return status_.generation;
}

BenchEvent Bench::poll() {
  if (!running_) return {};
  if (ended_.exchange(false)) {
    BenchEvent e;
    e.kind = end_reason_.kind == StopReason::Kind::kDeviceFailed ? BenchEvent::Kind::kFailed
                                                                 : BenchEvent::Kind::kEnded;
    e.message = end_reason_.message;
    stop();
    return e;
  }
  if (setup_.clip_protection && clipped_.load()) {
    stop();
    const auto s = status();
    const bool sensor = s.snapshot && s.snapshot->clipped_sensor_samples > 0;
    return {BenchEvent::Kind::kClipped,
            std::string(sensor ? "the ME channel" : "the reference channel") +
                " clipped: the noise is off; lower the level or the input gain, then start again"};
  }
  return {};
}

void Bench::on_input(const float* interleaved, int frames) {
  // After a stop request the measurement is over: what the device still
  // delivers (a fast replay released from wait_for_space into a full ring) is
  // not part of it, and not a loss.
  if (device_stopping_.load()) return;
  const auto stride = static_cast<std::size_t>(channels_);
  for (int i = 0; i < frames; ++i) {
    const float* f = interleaved + static_cast<std::size_t>(i) * stride;
    if (!ring_.try_enqueue({f[sensor_channel_], f[reference_channel_]})) ++dropped_;
  }
}

void Bench::on_stopped(const StopReason& reason) {
  end_reason_ = reason;
  ended_ = true;
}

void Bench::wait_for_space(int frames) {
  while (!device_stopping_.load() &&
         ring_.size_approx() + static_cast<std::size_t>(frames) > kRingFrames)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void Bench::work() {
  const Clock::time_point t0 = Clock::now();
  double last_flush_s = 0.0;
  for (;;) {
    const bool final = stopping_.load();
    block_.clear();
    std::array<float, 2> pair;
    while (block_.size() < 2 * kDrainFrames && ring_.try_dequeue(pair)) {
      block_.push_back(pair[0]);
      block_.push_back(pair[1]);
    }
    const std::size_t n = block_.size() / 2;
    if (n > 0) {
      std::lock_guard lock(mutex_);
      characterizer_->push_interleaved(block_.data(), n, 2, 0, 1);
      if (writer_) writer_->append(block_.data(), n);
      if (characterizer_->clipped_sensor_samples() + characterizer_->clipped_reference_samples() >
          0)
        clipped_ = true;
    }
    const double now_s = seconds_since(t0);
    if (now_s - last_publish_s_ >= kPublishInterval_s) {
      std::lock_guard lock(mutex_);
      publish();
      last_publish_s_ = now_s;
    }
    if (now_s - last_flush_s >= kFlushInterval_s) {
      std::lock_guard lock(mutex_);
      if (writer_) writer_->flush();
      last_flush_s = now_s;
    }
    if (n == 0) {
      if (final) break;  // stopped, and the ring is empty
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::lock_guard lock(mutex_);
  publish();
}

void Bench::publish() {
  status_.seconds = static_cast<double>(characterizer_->frames()) / 48000.0;
  status_.recorded_frames = writer_ ? writer_->frames() : 0;
  if (characterizer_->segments() > 0) {
    status_.snapshot = characterizer_->snapshot();
    status_.progress = characterization::averaging_progress(status_.snapshot->transfer);
  }
  ++status_.generation;
}

}  // namespace metrack::io
