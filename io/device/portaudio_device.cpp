#include "io/device/portaudio_device.h"

#include <portaudio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include "core/error.h"

namespace metrack::io {

// The callbacks exchange time stamps through these; a lock-based fallback
// would make them block.
static_assert(std::atomic<double>::is_always_lock_free);
static_assert(std::atomic<std::uint64_t>::is_always_lock_free);

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

PaStream* pa(void* s) { return static_cast<PaStream*>(s); }

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct ChannelUse {
  std::string path;
  int channel;
};

std::vector<ChannelUse> input_uses(const Rig& rig) {
  std::vector<ChannelUse> uses;
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t j = 0; j < rig.actuators[a].coils.size(); ++j)
      uses.push_back({"actuators[" + std::to_string(a) + "].coils[" + std::to_string(j) +
                          "].current_channel",
                      rig.actuators[a].coils[j].current_channel});
  for (std::size_t s = 0; s < rig.sensors.size(); ++s)
    for (std::size_t i = 0; i < rig.sensors[s].elements.size(); ++i)
      uses.push_back({"sensors[" + std::to_string(s) + "].elements[" + std::to_string(i) +
                          "].input_channel",
                      rig.sensors[s].elements[i].input_channel});
  return uses;
}

std::vector<ChannelUse> output_uses(const Rig& rig, const std::optional<int>& helmholtz) {
  std::vector<ChannelUse> uses;
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t j = 0; j < rig.actuators[a].coils.size(); ++j)
      uses.push_back({"actuators[" + std::to_string(a) + "].coils[" + std::to_string(j) +
                          "].output_channel",
                      rig.actuators[a].coils[j].output_channel});
  if (helmholtz) uses.push_back({"helmholtz_output_channel", *helmholtz});
  return uses;
}

// "portaudio:pulse has 2 input channels, the rig needs 18
// (actuators[1].coils[2].current_channel = 17, ..., and 13 more on channels >= 2)"
void require_channels(const std::string& device, const char* direction, int have,
                      std::vector<ChannelUse> uses) {
  int needed = 0;
  for (const auto& u : uses) needed = std::max(needed, u.channel + 1);
  if (needed <= have) return;
  std::vector<ChannelUse> beyond;
  for (auto& u : uses)
    if (u.channel >= have) beyond.push_back(std::move(u));
  std::stable_sort(beyond.begin(), beyond.end(),
                   [](const ChannelUse& a, const ChannelUse& b) { return a.channel > b.channel; });
  constexpr std::size_t kShown = 3;
  std::ostringstream s;
  s << device << " has " << have << " " << direction << " channels, the rig needs " << needed
    << " (";
  for (std::size_t k = 0; k < std::min(kShown, beyond.size()); ++k)
    s << (k ? ", " : "") << beyond[k].path << " = " << beyond[k].channel;
  if (beyond.size() > kShown)
    s << ", and " << beyond.size() - kShown << " more on channels >= " << have;
  s << ")";
  throw Error(s.str());
}

void check_rate(const std::string& device, const char* direction, const PaStreamParameters& p,
                double rate_hz) {
  const bool input = std::string(direction) == "input";
  const PaError e = input ? Pa_IsFormatSupported(&p, nullptr, rate_hz)
                          : Pa_IsFormatSupported(nullptr, &p, rate_hz);
  if (e == paFormatIsSupported) return;
  std::ostringstream s;
  s << device << " cannot " << (input ? "record" : "play") << " " << p.channelCount
    << " channels of float32 at sample_rate_hz = " << rate_hz << ": " << Pa_GetErrorText(e);
  throw Error(s.str());
}

}  // namespace

std::string LatencyReport::to_string() const {
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << "input latency " << input_latency_s
    << " s, output latency " << output_latency_s << " s";
  if (measured)
    s << "; output sample 0 left the DAC " << output_start_minus_input_start_s
      << " s after input sample 0 entered the ADC: a loopback returns output sample n as "
         "input sample n + "
      << std::setprecision(1) << loopback_offset_samples;
  else
    s << "; stream time stamps not measured yet";
  return s.str();
}

PortAudioDevice::PortAudioDevice(PortAudioOptions options)
    : options_(std::move(options)),
      input_epoch_s_(kNaN),
      output_epoch_s_(kNaN),
      input_latency_s_(kNaN),
      output_latency_s_(kNaN) {
  if (!(options_.suggested_latency_s > 0.0))
    throw Error("portaudio: suggested latency must be positive");
  if (!(options_.stall_timeout_s > 0.0) || !(options_.start_timeout_s > 0.0))
    throw Error("portaudio: stall and start timeouts must be positive");
  if (options_.input_channels < 0 || options_.output_channels < 0 ||
      options_.frames_per_buffer < 0)
    throw Error("portaudio: channel counts and buffer size must be >= 0");
}

PortAudioDevice::~PortAudioDevice() {
  stop();
  join_monitor();
  close_streams();
}

DeviceInfo PortAudioDevice::info() const {
  std::lock_guard lock(control_mutex_);
  return info_;
}

void PortAudioDevice::close_streams() {
  std::lock_guard lock(control_mutex_);
  // Pa_CloseStream aborts a stream that still runs; stop() has been called.
  if (input_stream_ != nullptr) Pa_CloseStream(pa(input_stream_));
  if (output_stream_ != nullptr) Pa_CloseStream(pa(output_stream_));
  input_stream_ = output_stream_ = nullptr;
  input_latency_s_ = kNaN;
  output_latency_s_ = kNaN;
  info_ = DeviceInfo{};
}

void PortAudioDevice::open(const Rig& rig, DeviceSink& sink) {
  {
    std::lock_guard lock(control_mutex_);
    if (running_) throw Error("portaudio: open() while running, stop() first");
  }
  join_monitor();
  close_streams();
  if (!session_) session_.emplace();
  // Opening ALSA devices: PortAudio's own failure lines (device_list.h QuietStderr).
  const QuietStderr quiet;

  const std::string in_name =
      options_.input_device_name.empty() ? options_.device_name : options_.input_device_name;
  const std::string out_name =
      options_.output_device_name.empty() ? options_.device_name : options_.output_device_name;
  const int in_dev = find_audio_device(options_.host_api, in_name, StreamDirection::kInput);
  const int out_dev = find_audio_device(options_.host_api, out_name, StreamDirection::kOutput);
  const PaDeviceInfo* in_info = Pa_GetDeviceInfo(in_dev);
  const PaDeviceInfo* out_info = Pa_GetDeviceInfo(out_dev);
  const std::string in_label = std::string("portaudio:") + in_info->name;
  const std::string out_label = std::string("portaudio:") + out_info->name;
  const std::string name = in_dev == out_dev ? in_label : in_label + "+" + out_info->name;

  auto channel_count = [](const std::string& label, const char* dir, int asked, int has) {
    if (asked > has)
      throw Error(label + " has " + std::to_string(has) + " " + dir + " channels, " + dir +
                  "_channels = " + std::to_string(asked) + " asked for more");
    return asked > 0 ? asked : has;
  };
  const int in_ch =
      channel_count(in_label, "input", options_.input_channels, in_info->maxInputChannels);
  const int out_ch =
      channel_count(out_label, "output", options_.output_channels, out_info->maxOutputChannels);
  require_channels(in_label, "input", in_ch, input_uses(rig));
  require_channels(
      out_label, "output", out_ch,
      output_uses(options_.drive_coils ? rig : Rig{}, options_.helmholtz_output_channel));
  if (in_ch <= 0) throw Error(in_label + " has no input channels");
  if (out_ch <= 0) throw Error(out_label + " has no output channels");

  PaStreamParameters in_p{};
  in_p.device = in_dev;
  in_p.channelCount = in_ch;
  in_p.sampleFormat = paFloat32;  // interleaved, as DeviceSink::on_input takes it
  in_p.suggestedLatency = options_.suggested_latency_s;
  PaStreamParameters out_p = in_p;
  out_p.device = out_dev;
  out_p.channelCount = out_ch;
  check_rate(in_label, "input", in_p, rig.sample_rate_hz);
  check_rate(out_label, "output", out_p, rig.sample_rate_hz);

  std::optional<HelmholtzNoiseConfig> noise;
  if (options_.helmholtz_output_channel) {
    HelmholtzNoiseConfig n;
    n.output_channel = *options_.helmholtz_output_channel;
    n.rms_v = options_.helmholtz_noise_rms_v;
    n.low_hz = options_.helmholtz_noise_low_hz;
    n.high_hz = options_.helmholtz_noise_high_hz;
    n.seed = options_.noise_seed;
    noise = n;
  }
  // Coils off: the output renders no carrier (a rig without actuators).
  Rig played = rig;
  if (!options_.drive_coils) played.actuators.clear();
  auto output = std::make_unique<CarrierOutput>(played, out_ch, options_.fade_s, noise);

  // Dither off: dither would add noise next to the carriers when the host
  // format is integer. Clipping stays on (it only acts beyond full scale).
  const unsigned long fpb = options_.frames_per_buffer > 0
                                ? static_cast<unsigned long>(options_.frames_per_buffer)
                                : paFramesPerBufferUnspecified;
  std::lock_guard lock(control_mutex_);
  sink_ = &sink;
  sample_rate_hz_ = rig.sample_rate_hz;
  output_ = std::move(output);
  PaStream* in_s = nullptr;
  PaStream* out_s = nullptr;
  PaError e = Pa_OpenStream(&in_s, &in_p, nullptr, rig.sample_rate_hz, fpb, paDitherOff,
                            &PortAudioDevice::input_trampoline, this);
  if (e != paNoError) throw Error(in_label + ": cannot open the input stream: " + Pa_GetErrorText(e));
  e = Pa_OpenStream(&out_s, nullptr, &out_p, rig.sample_rate_hz, fpb, paDitherOff,
                    &PortAudioDevice::output_trampoline, this);
  if (e != paNoError) {
    Pa_CloseStream(in_s);
    throw Error(out_label + ": cannot open the output stream: " + Pa_GetErrorText(e));
  }
  input_stream_ = in_s;
  output_stream_ = out_s;
  Pa_SetStreamFinishedCallback(in_s, &PortAudioDevice::input_finished);
  Pa_SetStreamFinishedCallback(out_s, &PortAudioDevice::output_finished);
  // A host that resamples behind our back would shift every carrier.
  for (PaStream* s : {in_s, out_s}) {
    const PaStreamInfo* si = Pa_GetStreamInfo(s);
    if (si != nullptr && std::abs(si->sampleRate - rig.sample_rate_hz) > 1e-6 * rig.sample_rate_hz) {
      std::ostringstream m;
      m << name << " runs at " << si->sampleRate << " Hz, sample_rate_hz = " << rig.sample_rate_hz;
      Pa_CloseStream(in_s);
      Pa_CloseStream(out_s);
      input_stream_ = output_stream_ = nullptr;
      throw Error(m.str());
    }
  }
  if (const PaStreamInfo* si = Pa_GetStreamInfo(in_s)) input_latency_s_ = si->inputLatency;
  if (const PaStreamInfo* si = Pa_GetStreamInfo(out_s)) output_latency_s_ = si->outputLatency;
  name_ = name;
  info_.name = name;
  info_.input_channels = in_ch;
  info_.output_channels = out_ch;
  info_.sample_rate_hz = rig.sample_rate_hz;
  info_.real_time = true;
}

void PortAudioDevice::start() {
  if (monitor_.joinable() && monitor_.get_id() == std::this_thread::get_id())
    throw Error("portaudio: start() from on_stopped is not supported");
  join_monitor();  // a previous run's monitor, possibly inside on_stopped
  std::lock_guard lock(control_mutex_);
  if (input_stream_ == nullptr || output_stream_ == nullptr)
    throw Error("portaudio: start() before open()");
  if (running_) return;
  output_->restart();
  input_overflows_ = 0;
  output_underflows_ = 0;
  input_frames_ = 0;
  output_frames_ = 0;
  input_callbacks_ = 0;
  input_epoch_s_ = kNaN;
  output_epoch_s_ = kNaN;
  input_finished_ = false;
  output_finished_ = false;
  output_started_ = false;
  deliver_.store(true, std::memory_order_release);
  const QuietStderr quiet;
  // Input first and output right after; the output's callback holds the
  // carriers back until the input delivers (on_output_callback), so a
  // loopback sees the whole fade-in.
  PaError e = Pa_StartStream(pa(input_stream_));
  if (e != paNoError) {
    deliver_ = false;
    throw Error(name_ + ": cannot start the input stream: " + Pa_GetErrorText(e));
  }
  e = Pa_StartStream(pa(output_stream_));
  if (e != paNoError) {
    Pa_AbortStream(pa(input_stream_));
    deliver_ = false;
    throw Error(name_ + ": cannot start the output stream: " + Pa_GetErrorText(e));
  }
  running_ = true;
  {
    std::lock_guard m(monitor_mutex_);
    monitor_exit_ = false;
  }
  monitor_ = std::thread(&PortAudioDevice::monitor_loop, this);
}

void PortAudioDevice::stop() {
  const bool on_monitor =
      monitor_.joinable() && monitor_.get_id() == std::this_thread::get_id();
  {
    std::lock_guard lock(control_mutex_);
    if (running_) {
      // Let the callback play the fade-out, then let PortAudio drain what is
      // buffered (Pa_StopStream, unlike Pa_AbortStream, plays it out). The
      // input runs on meanwhile: the sink sees the fade-out come back.
      output_->request_fade_out();
      const PaStreamInfo* si = Pa_GetStreamInfo(pa(output_stream_));
      const double latency = si != nullptr ? si->outputLatency : options_.suggested_latency_s;
      const double deadline = steady_seconds() + options_.fade_s + 2.0 * latency + 0.5;
      // Carriers that never started (no input came) have nothing to fade.
      while (output_started_.load() && !output_->faded_out() && steady_seconds() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      Pa_StopStream(pa(output_stream_));
      Pa_StopStream(pa(input_stream_));
      deliver_.store(false, std::memory_order_release);
      running_ = false;
    }
  }
  if (!on_monitor) join_monitor();
}

void PortAudioDevice::join_monitor() {
  {
    std::lock_guard m(monitor_mutex_);
    monitor_exit_ = true;
  }
  monitor_wake_.notify_all();
  if (monitor_.joinable() && monitor_.get_id() != std::this_thread::get_id()) monitor_.join();
}

LatencyReport PortAudioDevice::latency_report() const {
  LatencyReport r;
  std::lock_guard lock(control_mutex_);
  if (input_stream_ != nullptr)
    if (const PaStreamInfo* si = Pa_GetStreamInfo(pa(input_stream_)))
      r.input_latency_s = si->inputLatency;
  if (output_stream_ != nullptr)
    if (const PaStreamInfo* si = Pa_GetStreamInfo(pa(output_stream_)))
      r.output_latency_s = si->outputLatency;
  const double in0 = input_epoch_s_.load();
  const double out0 = output_epoch_s_.load();
  if (std::isfinite(in0) && std::isfinite(out0)) {
    r.measured = true;
    r.output_start_minus_input_start_s = out0 - in0;
    r.loopback_offset_samples = (out0 - in0) * sample_rate_hz_;
  }
  return r;
}

DeviceHealth PortAudioDevice::health() const {
  DeviceHealth h;
  const double in_s = input_latency_s_.load(), out_s = output_latency_s_.load();
  if (std::isfinite(in_s)) h.input_latency_s = in_s;
  if (std::isfinite(out_s)) h.output_latency_s = out_s;
  const double in0 = input_epoch_s_.load(), out0 = output_epoch_s_.load();
  if (std::isfinite(in0) && std::isfinite(out0) && sample_rate_hz_ > 0.0)
    h.loopback_offset_samples = (out0 - in0) * sample_rate_hz_;
  h.input_overflows = input_overflows_.load();
  h.output_underflows = output_underflows_.load();
  return h;
}

std::string PortAudioDevice::check_streams() const {
  struct Watched {
    const char* direction;
    void* stream;
    bool finished;
  };
  const Watched watched[] = {{"input", input_stream_, input_finished_.load()},
                             {"output", output_stream_, output_finished_.load()}};
  for (const Watched& w : watched) {
    const PaError active = Pa_IsStreamActive(pa(w.stream));
    if (active < 0) return std::string(w.direction) + " stream: " + Pa_GetErrorText(active);
    if (w.finished || active == 0)
      return std::string(w.direction) +
             " stream is no longer active (the device or its server went away)";
  }
  return "";
}

void PortAudioDevice::monitor_loop() {
  std::uint64_t last_callbacks = 0;
  double last_change_s = steady_seconds();
  for (;;) {
    {
      std::unique_lock m(monitor_mutex_);
      if (monitor_wake_.wait_for(m, std::chrono::milliseconds(50), [&] { return monitor_exit_; }))
        return;
    }
    // stop() holds the lock while it fades out and stops: nothing to watch then.
    std::unique_lock lock(control_mutex_, std::try_to_lock);
    if (!lock.owns_lock()) continue;
    if (!running_) return;
    const double now = steady_seconds();
    std::string why = check_streams();
    const std::uint64_t callbacks = input_callbacks_.load();
    if (callbacks != last_callbacks) {
      last_callbacks = callbacks;
      last_change_s = now;
    } else if (why.empty() &&
               now - last_change_s >
                   (callbacks == 0 ? options_.start_timeout_s : options_.stall_timeout_s)) {
      std::ostringstream s;
      s << "no input for " << std::fixed << std::setprecision(1) << now - last_change_s << " s";
      why = s.str();
    }
    if (why.empty()) continue;
    // Nothing may reach the sink after on_stopped: abort both streams (which
    // returns once their callbacks have finished) before telling it.
    deliver_.store(false, std::memory_order_release);
    Pa_AbortStream(pa(output_stream_));
    Pa_AbortStream(pa(input_stream_));
    running_ = false;
    lock.unlock();
    sink_->on_stopped({StopReason::Kind::kDeviceFailed, name_ + ": stream stopped: " + why});
    return;
  }
}

int PortAudioDevice::input_trampoline(const void* input, void*, unsigned long frames,
                                      const PaStreamCallbackTimeInfo* time, unsigned long flags,
                                      void* self) {
  return static_cast<PortAudioDevice*>(self)->on_input_callback(static_cast<const float*>(input),
                                                                frames, time, flags);
}

int PortAudioDevice::output_trampoline(const void*, void* output, unsigned long frames,
                                       const PaStreamCallbackTimeInfo* time, unsigned long flags,
                                       void* self) {
  return static_cast<PortAudioDevice*>(self)->on_output_callback(static_cast<float*>(output),
                                                                 frames, time, flags);
}

void PortAudioDevice::input_finished(void* self) {
  static_cast<PortAudioDevice*>(self)->input_finished_.store(true);
}

void PortAudioDevice::output_finished(void* self) {
  static_cast<PortAudioDevice*>(self)->output_finished_.store(true);
}

int PortAudioDevice::on_input_callback(const float* input, unsigned long frames,
                                       const PaStreamCallbackTimeInfo* time,
                                       unsigned long flags) {
  input_callbacks_.fetch_add(1, std::memory_order_relaxed);
  if (flags & paInputOverflow) input_overflows_.fetch_add(1, std::memory_order_relaxed);
  // An input-only stream always has a buffer; the check guards the sink.
  if (!deliver_.load(std::memory_order_acquire) || input == nullptr) return paContinue;
  const std::uint64_t before = input_frames_.load(std::memory_order_relaxed);
  if (time != nullptr && time->inputBufferAdcTime > 0.0)
    input_epoch_s_.store(time->inputBufferAdcTime - static_cast<double>(before) / sample_rate_hz_,
                         std::memory_order_relaxed);
  sink_->on_input(input, static_cast<int>(frames));
  input_frames_.store(before + frames, std::memory_order_relaxed);
  return paContinue;
}

int PortAudioDevice::on_output_callback(float* output, unsigned long frames,
                                        const PaStreamCallbackTimeInfo* time,
                                        unsigned long flags) {
  if (flags & paOutputUnderflow) output_underflows_.fetch_add(1, std::memory_order_relaxed);
  // The carriers wait for the input: until the first input block reached the
  // sink the output plays silence and output sample 0 (the fade-in's start)
  // has not come. An input that starts late (PulseAudio's null sink: up to
  // 2 s; interfaces that open capture after playback) would otherwise miss the
  // fade-in and begin the recording at full carrier amplitude
  // (docs/user/real-rig.md#the-first-samples-of-a-recording).
  if (!output_started_.load(std::memory_order_relaxed)) {
    if (input_frames_.load(std::memory_order_acquire) == 0) {
      std::fill(output, output + frames * static_cast<unsigned long>(output_->output_channels()),
                0.0f);
      return paContinue;
    }
    output_started_.store(true, std::memory_order_release);
  }
  const std::uint64_t before = output_frames_.load(std::memory_order_relaxed);
  if (time != nullptr && time->outputBufferDacTime > 0.0)
    output_epoch_s_.store(time->outputBufferDacTime - static_cast<double>(before) / sample_rate_hz_,
                          std::memory_order_relaxed);
  output_->render(output, static_cast<int>(frames));
  output_frames_.store(before + frames, std::memory_order_relaxed);
  return paContinue;
}

}  // namespace metrack::io
