#pragma once
// An audio interface through PortAudio: plays the rig's carriers (and the
// optional Helmholtz noise) on its outputs and hands every input block to the
// sink (the Device contract in device.h).
//
// Two streams, not one full-duplex stream: on PulseAudio's ALSA device a
// low-latency full-duplex stream came back off-pitch in about half the runs
// (seen with PulseAudio's ALSA device). They run at the same rate and start back to back;
// latency_report() tells how far apart they are.
//
// Both streams open every channel the device has (or the count given in the
// options): unused outputs are written with silence rather than left to the
// host. PulseAudio, given fewer channels than its sink has, fills the sink's
// side channels with a mix of the front and rear ones - a carrier would
// appear on channels the rig never drove.
//
// Threads: the control thread calls open/start/stop; PortAudio runs the two
// callbacks (no allocation, lock, I/O or logging there: they only render the
// carriers, call sink.on_input and count overflows); a monitor thread wakes
// every 50 ms and reports a stream that died (finished by itself, became
// inactive, or delivered no input for a second) through sink.on_stopped once.
//
// Lifecycle: construct (cheap, no PortAudio yet) -> open(rig, sink): starts a
// PortAudio session, finds the devices, checks channels and the rate, opens
// both streams, throws metrack::Error naming the mismatch -> start(): both
// streams run; the output plays silence until the first input block reached
// the sink, and then output sample 0, the start of the fade-in, so every
// recording holds the fade-in -> stop() [any
// thread, also from sink.on_stopped; never from sink.on_input]: plays the
// fade-out (fade_s plus the output latency), stops both streams, returns when
// no callback runs -> start() again (a new run from sample 0) or open() again
// (another rig) -> destructor stops and closes.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "io/device/carrier_output.h"
#include "io/device/device.h"
#include "io/device/device_list.h"

struct PaStreamCallbackTimeInfo;  // <portaudio.h>, kept out of this header

namespace metrack::io {

struct PortAudioOptions {
  std::string host_api;     // case-insensitive substring, e.g. "ALSA", "JACK"; empty = any
  std::string device_name;  // substring match; empty = the default device
  // Overrides of device_name for one direction (an interface whose capture
  // and playback are separate devices).
  std::string input_device_name, output_device_name;
  double suggested_latency_s = 0.1;
  // Channels to open; 0 = every channel the device has (see above).
  int input_channels = 0;
  int output_channels = 0;
  // PortAudio's buffer size in frames; 0 = let the host choose.
  int frames_per_buffer = 0;
  std::optional<int> helmholtz_output_channel;
  double helmholtz_noise_rms_v = 0.0;  // band-limited noise on that channel
  double helmholtz_noise_low_hz = 6000.0, helmholtz_noise_high_hz = 9000.0;
  // false: the rig's coil outputs stay silent (a Helmholtz sweep whose
  // spectra must not hold the carriers); the Helmholtz noise still plays.
  bool drive_coils = true;
  std::uint64_t noise_seed = 1;
  double fade_s = 0.05;  // raised-cosine fade-in at start, fade-out at stop
  // The monitor reports a failure when no input arrived for this long.
  double stall_timeout_s = 1.0;
  // ... and before the first input block. PulseAudio's null sink took up to
  // 2 s here to deliver the first monitor block after the streams started.
  double start_timeout_s = 5.0;
};

// How the two streams line up, for the session log and alignment checks.
struct LatencyReport {
  double input_latency_s = 0.0;   // PortAudio's figure for the opened streams
  double output_latency_s = 0.0;
  // From the callbacks' time stamps (inputBufferAdcTime, outputBufferDacTime),
  // false until both streams have delivered a callback in this run.
  bool measured = false;
  // Time at which output sample 0 leaves the DAC minus the time at which
  // input sample 0 entered the ADC, seconds.
  double output_start_minus_input_start_s = 0.0;
  // Predicted loopback alignment: output sample n arrives (through a cable
  // from output to input) as input sample n + this. Round trip = this / fs.
  double loopback_offset_samples = 0.0;
  std::string to_string() const;
};

class PortAudioDevice final : public Device {
 public:
  explicit PortAudioDevice(PortAudioOptions options = {});
  ~PortAudioDevice() override;
  PortAudioDevice(const PortAudioDevice&) = delete;
  PortAudioDevice& operator=(const PortAudioDevice&) = delete;

  DeviceInfo info() const override;
  void open(const Rig& rig, DeviceSink& sink) override;
  void start() override;
  void stop() override;

  LatencyReport latency_report() const;
  // The figures of latency_report() and the counters below, lock-free (the
  // studio's status bar reads it while a stop() fades out).
  DeviceHealth health() const override;
  // Blocks the host reported as input overflow / output underflow (samples
  // lost or a gap played) in this run.
  std::uint64_t input_overflows() const { return input_overflows_.load(); }
  std::uint64_t output_underflows() const { return output_underflows_.load(); }
  // Input frames delivered to the sink and output frames rendered in this run.
  std::uint64_t input_frames() const { return input_frames_.load(); }
  std::uint64_t output_frames() const { return output_frames_.load(); }

 private:
  static int input_trampoline(const void* input, void* output, unsigned long frames,
                              const PaStreamCallbackTimeInfo* time, unsigned long flags,
                              void* self);
  static int output_trampoline(const void* input, void* output, unsigned long frames,
                               const PaStreamCallbackTimeInfo* time, unsigned long flags,
                               void* self);
  static void input_finished(void* self);
  static void output_finished(void* self);
  int on_input_callback(const float* input, unsigned long frames,
                        const PaStreamCallbackTimeInfo* time, unsigned long flags);
  int on_output_callback(float* output, unsigned long frames,
                         const PaStreamCallbackTimeInfo* time, unsigned long flags);

  void close_streams();
  void monitor_loop();
  // Under control_mutex_: why a stream died, empty while both run.
  std::string check_streams() const;
  void join_monitor();

  const PortAudioOptions options_;
  std::optional<PortAudioSession> session_;
  DeviceSink* sink_ = nullptr;
  DeviceInfo info_;
  std::string name_;  // "portaudio:pulse"
  double sample_rate_hz_ = 0.0;
  void* input_stream_ = nullptr;  // PaStream*
  void* output_stream_ = nullptr;
  std::unique_ptr<CarrierOutput> output_;

  // control_mutex_ serializes every Pa_* call on the streams (start, stop,
  // abort, close, state queries) between the control and monitor threads.
  mutable std::mutex control_mutex_;
  bool running_ = false;  // guarded by control_mutex_

  std::thread monitor_;
  std::mutex monitor_mutex_;
  std::condition_variable monitor_wake_;
  bool monitor_exit_ = false;  // guarded by monitor_mutex_

  // Shared with the callbacks.
  std::atomic<bool> deliver_{false};  // false: the input callback drops its block
  std::atomic<bool> input_finished_{false}, output_finished_{false};
  // The output callback began the carriers (after the first input block).
  std::atomic<bool> output_started_{false};
  std::atomic<std::uint64_t> input_overflows_{0}, output_underflows_{0};
  std::atomic<std::uint64_t> input_frames_{0}, output_frames_{0};
  std::atomic<std::uint64_t> input_callbacks_{0};
  // Stream time of input sample 0 at the ADC / output sample 0 at the DAC,
  // re-estimated in every callback; NaN until the first one.
  std::atomic<double> input_epoch_s_, output_epoch_s_;
  // The opened streams' latencies (Pa_GetStreamInfo), NaN while none is open.
  std::atomic<double> input_latency_s_, output_latency_s_;
};

}  // namespace metrack::io
