// Real audio through PortAudio: a private PulseAudio server with a 24-channel
// null sink, PortAudio's ALSA device "pulse" playing into the sink and
// recording its monitor. A loopback rig plays the six carriers on outputs
// 0-5 and reads them back as "sensor" inputs 0-5.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <thread>
#include <vector>

#include "core/dsp/matched_filter_bank.h"
#include "core/error.h"
#include "core/rig.h"
#include "core/sim/hardware.h"
#include "core/units.h"
#include "io/device/device_list.h"
#include "io/device/portaudio_device.h"
#include "tests/io/device/pulse_server.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kFs = 48000.0;

// Collects what the device delivers into memory reserved up front: on_input
// runs on the audio thread and must not allocate.
class CollectingSink : public DeviceSink {
 public:
  void reserve(int channels, SampleIndex frames) {
    channels_ = channels;
    data_.assign(static_cast<std::size_t>(channels) * static_cast<std::size_t>(frames), 0.0f);
    frames_ = 0;
    calls_ = 0;
  }
  void on_input(const float* interleaved, int frames) override {
    calls_.fetch_add(1);
    if (stopped_.load() > 0) calls_after_stop_.fetch_add(1);
    const SampleIndex have = frames_.load();
    const SampleIndex room = capacity() - have;
    const SampleIndex n = std::min<SampleIndex>(frames, room);
    if (n > 0)
      std::copy(interleaved, interleaved + n * channels_,
                data_.begin() + static_cast<std::ptrdiff_t>(have * channels_));
    frames_.store(have + std::max<SampleIndex>(n, 0));
  }
  void on_stopped(const StopReason& reason) override {
    reason_ = reason;
    stopped_.fetch_add(1);
  }

  SampleIndex capacity() const {
    return channels_ > 0 ? static_cast<SampleIndex>(data_.size()) / channels_ : 0;
  }
  SampleIndex frames() const { return frames_.load(); }
  int calls() const { return calls_.load(); }
  int stopped() const { return stopped_.load(); }
  int calls_after_stop() const { return calls_after_stop_.load(); }
  const StopReason& reason() const { return reason_; }
  float at(SampleIndex n, int channel) const {
    return data_[static_cast<std::size_t>(n * channels_ + channel)];
  }
  int channels() const { return channels_; }

  // Waits until the buffer is full or `timeout_s` has passed.
  bool wait_full(double timeout_s) const {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (frames() < capacity() && Clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return frames() >= capacity();
  }

 private:
  int channels_ = 0;
  std::vector<float> data_;
  std::atomic<SampleIndex> frames_{0};
  std::atomic<int> calls_{0}, stopped_{0}, calls_after_stop_{0};
  StopReason reason_;
};

// default_rig()'s carriers, wired so that coil k's output k comes back on
// input k: the sensor elements of S0/S1 sit on inputs 0-5; the current
// channels (6-11) stay silent. Drives below full scale (default_rig's 1.2 V
// rms fits its 2 V outputs, not an interface of 1 V).
Rig loopback_rig() {
  Rig rig = sim::default_rig();
  const double drive[2] = {0.5, 0.3};  // peaks 0.707 and 0.424 of full scale
  for (int a = 0; a < 2; ++a) {
    rig.actuators[a].drive_rms_v = drive[a];
    for (int j = 0; j < 3; ++j) {
      rig.actuators[a].coils[j].output_channel = 3 * a + j;
      rig.actuators[a].coils[j].current_channel = 6 + 3 * a + j;
    }
  }
  rig.sensors.resize(2);
  for (int s = 0; s < 2; ++s)
    for (int i = 0; i < 3; ++i) rig.sensors[s].elements[i].input_channel = 3 * s + i;
  validate_rig(rig);
  return rig;
}

double commanded_amplitude(const Rig& rig, int coil) {
  return std::sqrt(2.0) * rig.actuators[coil / 3].drive_rms_v / rig.output_full_scale_v;
}

PortAudioOptions pulse_options() {
  PortAudioOptions o;
  o.host_api = "ALSA";
  o.device_name = "pulse";
  o.suggested_latency_s = 0.1;
  return o;
}

class PortAudioLoopback : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<test::PulseLoopbackServer>(24);
    if (server_->unavailable()) GTEST_SKIP() << server_->problem();
    ASSERT_TRUE(server_->running()) << server_->problem();
  }
  void TearDown() override { server_.reset(); }

  std::unique_ptr<test::PulseLoopbackServer> server_;
};

// Delay of the loopback in samples: coarse from the fade-in's midpoint, then
// exact from the carriers' phases (each carrier's phase fixes the delay
// modulo its period; together they fix it within +-20 samples of the coarse
// value).
struct DelayEstimate {
  SampleIndex coarse = -1;
  SampleIndex exact = -1;
  double phase_residual_rad = 0.0;
};

DelayEstimate estimate_delay(const CollectingSink& sink, const Rig& rig, int fade_samples,
                             const std::vector<std::complex<double>>& phasors) {
  DelayEstimate d;
  // |x| first exceeds half the amplitude just after the raised cosine passes
  // 0.5, i.e. output sample fade/2, give or take one carrier period (7 samples).
  const double half = 0.5 * commanded_amplitude(rig, 0);
  for (SampleIndex n = 0; n < sink.frames(); ++n)
    if (std::abs(sink.at(n, 0)) > half) {
      d.coarse = n - fade_samples / 2;
      break;
    }
  if (d.coarse < 0) return d;
  double best = 1e9;
  for (SampleIndex D = d.coarse - 20; D <= d.coarse + 20; ++D) {
    double r = 0.0;
    for (int c = 0; c < 6; ++c) {
      const double f = rig.actuators[c / 3].coils[c % 3].frequency_hz;
      // A cos(2 pi f (n - D)/fs) demodulated at global index n: angle -2 pi f D / fs.
      const double expect = -kTwoPi * f * static_cast<double>(D) / kFs;
      r += std::abs(std::arg(phasors[c] * std::polar(1.0, -expect)));
    }
    if (r < best) {
      best = r;
      d.exact = D;
    }
  }
  d.phase_residual_rad = best / 6.0;
  return d;
}

TEST_F(PortAudioLoopback, SixCarriersReturnOnTheirOwnChannels) {
  const Rig rig = loopback_rig();
  PortAudioDevice device(pulse_options());
  CollectingSink sink;
  device.open(rig, sink);
  const DeviceInfo info = device.info();
  EXPECT_EQ(info.name, "portaudio:pulse");
  EXPECT_EQ(info.sample_rate_hz, kFs);
  ASSERT_GE(info.input_channels, 24);
  ASSERT_GE(info.output_channels, 6);
  sink.reserve(info.input_channels, static_cast<SampleIndex>(2.0 * kFs));

  device.start();
  ASSERT_TRUE(sink.wait_full(8.0)) << "only " << sink.frames() << " frames in 8 s; output "
                                   << device.output_frames() << " frames; stopped "
                                   << sink.stopped() << ": " << sink.reason().message;
  const LatencyReport latency = device.latency_report();
  const auto t0 = Clock::now();
  device.stop();
  const double stop_s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GE(stop_s, 0.05) << "stop() returned before the fade-out could play";
  EXPECT_LT(stop_s, 1.0);
  EXPECT_EQ(device.input_overflows(), 0u);
  EXPECT_EQ(sink.stopped(), 0) << sink.reason().message;

  // Matched-filter bank over the inputs 0-5, frames of 512 with the global
  // input index; windows that start before 0.5 s are discarded.
  const int L = rig.matched_filter_length, F = rig.frame_size;
  std::vector<double> carriers;
  for (const auto& a : rig.actuators)
    for (const auto& c : a.coils) carriers.push_back(c.frequency_hz);
  dsp::MatchedFilterBank bank(L, F, kFs, carriers, 6, {});
  dsp::MatchedFilterBank::RowMatrix x(F, 6);
  const Eigen::MatrixXd none(F, 0);
  const SampleIndex first_window = static_cast<SampleIndex>(0.5 * kFs);
  struct PerCarrier {
    double amp_min = 1e9, amp_max = 0.0, amp_sum = 0.0;
    double worst_crosstalk_db = -400.0;
    double phase_min = 1e9, phase_max = -1e9;
    std::complex<double> reference;
  };
  std::vector<PerCarrier> pc(6);
  int windows = 0;
  for (SampleIndex start = 0; start + F <= sink.frames(); start += F) {
    for (int n = 0; n < F; ++n)
      for (int c = 0; c < 6; ++c) x(n, c) = sink.at(start + n, c);
    bank.push_frame(x, none, start);
    if (!bank.window_full() || bank.window_end() - L < first_window) continue;
    ++windows;
    for (int c = 0; c < 6; ++c) {
      const std::complex<double> own = bank.element_phasor(c, c);
      PerCarrier& p = pc[c];
      const double a = std::abs(own);
      p.amp_min = std::min(p.amp_min, a);
      p.amp_max = std::max(p.amp_max, a);
      p.amp_sum += a;
      // Phase relative to the first window's: a steady carrier keeps it.
      if (windows == 1) p.reference = own;
      const double rel = std::arg(own / p.reference);
      p.phase_min = std::min(p.phase_min, rel);
      p.phase_max = std::max(p.phase_max, rel);
      for (int k = 0; k < 6; ++k) {
        if (k == c) continue;
        const double db = 20.0 * std::log10(std::abs(bank.element_phasor(c, k)) / a + 1e-300);
        p.worst_crosstalk_db = std::max(p.worst_crosstalk_db, db);
      }
    }
  }
  ASSERT_GE(windows, 100);

  std::vector<std::complex<double>> phasors;
  for (int c = 0; c < 6; ++c) phasors.push_back(bank.element_phasor(c, c));
  const DelayEstimate delay =
      estimate_delay(sink, rig, static_cast<int>(std::lround(0.05 * kFs)), phasors);

  std::printf("\n  %d windows of %d samples from 0.5 s to 2.0 s; 'pulse' via ALSA, %d in / %d out\n",
              windows, L, info.input_channels, info.output_channels);
  std::printf("  carrier   ch  commanded  measured(mean)  min..max rel.err     worst crosstalk  "
              "phase drift\n");
  for (int c = 0; c < 6; ++c) {
    const double want = commanded_amplitude(rig, c);
    const PerCarrier& p = pc[c];
    const double mean = p.amp_sum / windows;
    std::printf("  %7.0f Hz %2d  %9.6f  %14.8f  %+9.2e..%+9.2e  %9.1f dB  %8.2e deg\n",
                carriers[c], c, want, mean, p.amp_min / want - 1.0, p.amp_max / want - 1.0,
                p.worst_crosstalk_db, rad_to_deg(p.phase_max - p.phase_min));
    EXPECT_NEAR(p.amp_min / want, 1.0, 0.01) << "carrier " << carriers[c];
    EXPECT_NEAR(p.amp_max / want, 1.0, 0.01) << "carrier " << carriers[c];
    EXPECT_LT(p.worst_crosstalk_db, -60.0) << "carrier " << carriers[c];
    // Off-pitch playback (seen with full-duplex streams on 'pulse') turns
    // the phase from window to window.
    EXPECT_LT(p.phase_max - p.phase_min, deg_to_rad(0.1)) << "carrier " << carriers[c];
  }

  // Every input the rig did not drive stays silent: PulseAudio remixes
  // nothing into them (what happens when the output opens fewer channels).
  float stray = 0.0f;
  int stray_channel = -1;
  for (SampleIndex n = first_window; n < sink.frames(); ++n)
    for (int ch = 6; ch < info.input_channels; ++ch)
      if (std::abs(sink.at(n, ch)) > stray) {
        stray = std::abs(sink.at(n, ch));
        stray_channel = ch;
      }
  std::printf("  largest sample on the undriven inputs 6..%d: %.3g (channel %d)\n",
              info.input_channels - 1, stray, stray_channel);
  EXPECT_LT(stray, 1e-6f);

  std::printf("  overflows %llu, underflows %llu, stop() took %.3f s\n",
              static_cast<unsigned long long>(device.input_overflows()),
              static_cast<unsigned long long>(device.output_underflows()), stop_s);
  std::printf("  device's prediction: %s\n", latency.to_string().c_str());
  EXPECT_TRUE(latency.measured);
  // The round trip needs the fade-in on tape. PulseAudio's null sink starts
  // its monitor only once a client plays into it (up to ~1.5 s late here), and
  // then the fade-in has already gone by: the first captured sample is at
  // full amplitude. Then there is nothing to measure the delay from - say so.
  if (delay.coarse < 0) {
    std::printf("  round trip not measured: capture began after the fade-in had played\n");
    return;
  }
  std::printf("  round trip: %lld samples = %.2f ms (fade-in onset %lld, phase residual %.2g rad)\n",
              static_cast<long long>(delay.exact), 1e3 * delay.exact / kFs,
              static_cast<long long>(delay.coarse), delay.phase_residual_rad);
  // The fade-in's onset is on tape within a second of the start.
  EXPECT_GE(delay.coarse, 0);
  EXPECT_LT(delay.coarse, static_cast<SampleIndex>(kFs));
  // Whether the onset and the steady carriers' phases agree on a whole number
  // of samples is reported, not asserted: PulseAudio's null sink can slip its
  // capture by some samples in the first half second without flagging an
  // overflow (seen in 1 run of 9 here; docs/dev/testing.md#loopback). What
  // metrack controls, a steady phase from 0.5 s on, is asserted above.
  if (delay.phase_residual_rad >= 0.01)
    std::printf("  the onset and the carriers' phases disagree: the capture slipped after the "
                "onset\n");
}

TEST_F(PortAudioLoopback, RestartsAfterStopAndDeliversNothingWhileStopped) {
  const Rig rig = loopback_rig();
  PortAudioDevice device(pulse_options());
  CollectingSink sink;
  device.open(rig, sink);
  for (int run = 0; run < 2; ++run) {
    sink.reserve(device.info().input_channels, static_cast<SampleIndex>(0.6 * kFs));
    device.start();
    device.start();  // idempotent while running
    ASSERT_TRUE(sink.wait_full(5.0)) << "run " << run;
    device.stop();
    device.stop();  // idempotent
    const int calls = sink.calls();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_EQ(sink.calls(), calls) << "on_input after stop() returned, run " << run;
    // The carrier came back in this run too (sample 0 of each run is the
    // start of a new fade-in).
    float peak = 0.0f;
    for (SampleIndex n = sink.frames() - 4800; n < sink.frames(); ++n)
      peak = std::max(peak, std::abs(sink.at(n, 0)));
    EXPECT_NEAR(peak, commanded_amplitude(rig, 0), 0.01) << "run " << run;
  }
  EXPECT_EQ(sink.stopped(), 0);
}

TEST_F(PortAudioLoopback, HelmholtzNoiseComesBackOnItsChannelOnly) {
  const Rig rig = loopback_rig();
  PortAudioOptions o = pulse_options();
  o.helmholtz_output_channel = 12;
  o.helmholtz_noise_rms_v = 0.1;
  o.noise_seed = 7;
  PortAudioDevice device(o);
  CollectingSink sink;
  device.open(rig, sink);
  sink.reserve(device.info().input_channels, static_cast<SampleIndex>(1.5 * kFs));
  device.start();
  ASSERT_TRUE(sink.wait_full(6.0));
  device.stop();
  double sum2 = 0.0, other = 0.0;
  SampleIndex count = 0;
  for (SampleIndex n = static_cast<SampleIndex>(0.5 * kFs); n < sink.frames(); ++n, ++count) {
    sum2 += static_cast<double>(sink.at(n, 12)) * sink.at(n, 12);
    for (int ch : {11, 13}) other = std::max(other, static_cast<double>(std::abs(sink.at(n, ch))));
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(count));
  // In full-scale units: 0.1 V at the rig's output_full_scale_v (unity loopback).
  const double commanded = 0.1 / rig.output_full_scale_v;
  std::printf("  Helmholtz noise: rms %.5f on input 12 (commanded %.5f), neighbours peak %.2g\n",
              rms, commanded, other);
  // 1 s of 3 kHz-wide noise: the RMS estimate scatters by ~1/sqrt(2 B T) = 1.3 %.
  EXPECT_NEAR(rms / commanded, 1.0, 0.06);
  EXPECT_LT(other, 1e-6);
}

TEST_F(PortAudioLoopback, TooFewChannelsNamesTheRigChannels) {
  CollectingSink sink;
  PortAudioOptions o = pulse_options();
  o.device_name = "lab2";  // an ALSA device with exactly the two channels of sink lab2
  PortAudioDevice device(o);
  const std::string msg = test::error_message([&] { device.open(sim::default_rig(), sink); });
  std::printf("  %s\n", msg.c_str());
  EXPECT_NE(msg.find("portaudio:lab2 has 2 input channels, the rig needs 18 ("), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("actuators[1].coils[2].current_channel = 17"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more on channels >= 2"), std::string::npos) << msg;

  // Outputs: 'pulse' has 32; a coil on output 39 needs 40.
  Rig wide = loopback_rig();
  wide.actuators[1].coils[2].output_channel = 39;
  PortAudioDevice pulse(pulse_options());
  const std::string out_msg = test::error_message([&] { pulse.open(wide, sink); });
  std::printf("  %s\n", out_msg.c_str());
  EXPECT_NE(out_msg.find("portaudio:pulse has 32 output channels, the rig needs 40 "
                         "(actuators[1].coils[2].output_channel = 39)"),
            std::string::npos)
      << out_msg;

  // The Helmholtz channel counts too.
  PortAudioOptions h = pulse_options();
  h.helmholtz_output_channel = 32;
  PortAudioDevice helm(h);
  const std::string h_msg = test::error_message([&] { helm.open(loopback_rig(), sink); });
  EXPECT_NE(h_msg.find("helmholtz_output_channel = 32"), std::string::npos) << h_msg;
}

TEST_F(PortAudioLoopback, DeviceNotFoundListsTheAvailableOnes) {
  CollectingSink sink;
  PortAudioOptions o = pulse_options();
  o.device_name = "no-such-interface";
  PortAudioDevice device(o);
  const std::string msg = test::error_message([&] { device.open(loopback_rig(), sink); });
  std::printf("  %s\n", msg.c_str());
  EXPECT_NE(msg.find("no input device matching \"no-such-interface\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("ALSA: pulse (32 in, 32 out)"), std::string::npos) << msg;

  o.device_name = "pulse";
  o.host_api = "CoreAudio";
  PortAudioDevice wrong_api(o);
  const std::string api_msg = test::error_message([&] { wrong_api.open(loopback_rig(), sink); });
  EXPECT_NE(api_msg.find("host API \"CoreAudio\""), std::string::npos) << api_msg;
}

TEST_F(PortAudioLoopback, ClippingDriveIsRefused) {
  CollectingSink sink;
  PortAudioDevice device(pulse_options());
  Rig rig = loopback_rig();
  rig.output_full_scale_v = 1.0;
  rig.actuators[1].drive_rms_v = 1.2;  // 1.70 V peak at 1 V full scale
  const std::string msg = test::error_message([&] { device.open(rig, sink); });
  EXPECT_NE(msg.find("actuators[1].drive_rms_v = 1.2 V rms"), std::string::npos) << msg;
  EXPECT_NE(msg.find("output_full_scale_v = 1 V"), std::string::npos) << msg;
  EXPECT_NE(msg.find("clip"), std::string::npos) << msg;
}

TEST_F(PortAudioLoopback, ListsDevicesWithChannelsAndRate) {
  DeviceQuery q;
  q.input_channels = 18;
  q.output_channels = 6;
  const std::vector<AudioDeviceEntry> devices = list_audio_devices(q);
  const std::string table = format_device_list(devices, q);
  std::printf("%s", table.c_str());
  const auto find = [&](const std::string& name) {
    return std::find_if(devices.begin(), devices.end(),
                        [&](const AudioDeviceEntry& d) { return d.name == name; });
  };
  const auto pulse = find("pulse");
  ASSERT_NE(pulse, devices.end()) << table;
  EXPECT_EQ(pulse->host_api, "ALSA");
  EXPECT_EQ(pulse->max_input_channels, 32);
  EXPECT_EQ(pulse->max_output_channels, 32);
  EXPECT_TRUE(pulse->input_rate_supported) << pulse->input_note;
  EXPECT_TRUE(pulse->output_rate_supported) << pulse->output_note;
  const auto lab2 = find("lab2");
  ASSERT_NE(lab2, devices.end()) << table;
  EXPECT_EQ(lab2->max_input_channels, 2);
  EXPECT_FALSE(lab2->input_rate_supported);
  EXPECT_EQ(lab2->input_note, "needs 18 channels, has 2");
  EXPECT_NE(table.find("lab2"), std::string::npos);
  EXPECT_NE(table.find("no (needs 18 channels, has 2)"), std::string::npos) << table;
  EXPECT_EQ(PortAudioSession::active_count(), 0);
}

TEST_F(PortAudioLoopback, ServerKilledMidRunReportsDeviceFailedOnce) {
  const Rig rig = loopback_rig();
  PortAudioDevice device(pulse_options());
  CollectingSink sink;
  device.open(rig, sink);
  sink.reserve(device.info().input_channels, static_cast<SampleIndex>(10.0 * kFs));
  device.start();
  const auto until = Clock::now() + std::chrono::seconds(8);  // start-up: up to 2 s
  while (sink.frames() < static_cast<SampleIndex>(0.3 * kFs) && Clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(sink.frames(), static_cast<SampleIndex>(0.3 * kFs));

  const auto killed = Clock::now();
  server_->kill_server();
  while (sink.stopped() == 0 && Clock::now() < killed + std::chrono::seconds(5))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const double detect_s = std::chrono::duration<double>(Clock::now() - killed).count();
  ASSERT_EQ(sink.stopped(), 1) << "no on_stopped within 5 s of the server's death";
  std::printf("  detected after %.3f s: %s\n", detect_s, sink.reason().message.c_str());
  EXPECT_EQ(sink.reason().kind, StopReason::Kind::kDeviceFailed);
  EXPECT_EQ(sink.reason().message.rfind("portaudio:pulse: stream stopped: ", 0), 0u)
      << sink.reason().message;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(sink.stopped(), 1) << "on_stopped more than once";
  EXPECT_EQ(sink.calls_after_stop(), 0) << "on_input after on_stopped";
  device.stop();  // no-op after a failure, and quick
}

}  // namespace
}  // namespace metrack::io
