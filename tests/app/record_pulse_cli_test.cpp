// metrack record through a real audio interface: PortAudio -> a private PulseAudio null sink
// -> its monitor. Coil currents as commanded, the device statistics and the fade-in stored,
// a Helmholtz sweep's coils and stimulus, and the audio server dying mid-session.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/sim/hardware.h"
#include "io/rig_json.h"
#include "io/session_h5/session_reader.h"
#include "tests/io/device/pulse_server.h"
#include "tests/support/cli_runner.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::test::run;
using metrack::test::TempDir;
constexpr double kFrameRateHz = 48000.0 / 512.0;  // 93.75

// A real audio interface: PortAudio -> PulseAudio null sink -> its monitor.
// The coils' carriers are played on outputs 12-17 and come back on inputs
// 12-17, the rig's coil-current (shunt) channels: the engine must measure each
// coil's current as commanded.

// A private PulseAudio server with a 24-channel null sink per test.
class PulseRecordCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (server_.unavailable()) GTEST_SKIP() << server_.problem();
    ASSERT_TRUE(server_.running()) << server_.problem();
  }
  metrack::test::PulseLoopbackServer server_{24};
  TempDir dir;
};

TEST_F(PulseRecordCli, PortAudioLoopbackSessionMeasuresTheCommandedCurrents) {
  metrack::Rig rig = metrack::sim::default_rig();
  const double drive_rms_v[2] = {0.5, 0.3};  // below the outputs' full scale
  for (int a = 0; a < 2; ++a) {
    rig.actuators[a].drive_rms_v = drive_rms_v[a];
    for (int j = 0; j < 3; ++j) rig.actuators[a].coils[j].output_channel = 12 + 3 * a + j;
  }
  const std::string rig_path = dir.file("loopback-rig.json");
  metrack::io::write_rig_file(rig_path, rig);
  const std::string out = dir.file("pulse.h5");
  const auto r = run("devices");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pulse"), std::string::npos) << r.output;
  const auto rec = run("record --device portaudio:pulse --host-api ALSA --rig " + rig_path +
                       " --duration 5 --out " + out);
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  EXPECT_NE(rec.output.find("end: duration reached"), std::string::npos) << rec.output;

  const auto d = metrack::io::SessionReader(out).read_all();
  EXPECT_NEAR(static_cast<double>(d.frame_count()), 5.0 * kFrameRateHz, 1.0);
  ASSERT_EQ(d.coil_current_a.size(), 6u);
  // Input sample = output sample (unity loopback); current = volts / shunt.
  for (int c = 0; c < 6; ++c) {
    const double want_a = std::sqrt(2.0) * drive_rms_v[c / 3] / rig.output_full_scale_v *
                          rig.input_full_scale_v / rig.shunt_ohm;
    // The monitor starts late (~1 s of silence first): from the first frame
    // that hears the carrier, skip the fade-in (50 ms) and a full window
    // (40 ms), then every frame must hold the commanded current within 1 %.
    std::int64_t first = -1;
    for (std::int64_t k = 0; k < d.frame_count() && first < 0; ++k)
      if (std::abs(d.coil_current_a[c][k]) > 0.5 * want_a) first = k;
    ASSERT_GE(first, 0) << "coil " << c << ": the carrier never came back";
    double lo = 1e9, hi = 0.0;
    std::int64_t frames = 0;
    for (std::int64_t k = first + 10; k < d.frame_count(); ++k, ++frames) {
      const double amp = std::abs(d.coil_current_a[c][k]);
      lo = std::min(lo, amp);
      hi = std::max(hi, amp);
    }
    std::printf("  coil %d: commanded %.4f A, measured %.6f..%.6f A over %lld frames from %lld\n",
                c, want_a, lo, hi, static_cast<long long>(frames), static_cast<long long>(first));
    EXPECT_GE(frames, static_cast<std::int64_t>(2.0 * kFrameRateHz));
    EXPECT_NEAR(lo / want_a, 1.0, 0.01) << "coil " << c;
    EXPECT_NEAR(hi / want_a, 1.0, 0.01) << "coil " << c;
  }
}

// The device's own figures reach the summary and the session (/device): the
// latency PulseAudio reports for both streams (the suggested 0.1 s, give or
// take what the host rounds to), the loopback offset from the streams' time
// stamps, and the overflow / underflow counts (known, whatever they are on a
// loaded machine). And the recording holds the carriers' fade-in: silence at
// its first sample, then a raised cosine (the output waits for the input,
// io/device/portaudio_device.cpp on_output_callback).
TEST_F(PulseRecordCli, TheSessionStoresTheLatencyTheLostBlocksAndTheFadeIn) {
  metrack::Rig rig = metrack::sim::default_rig();
  for (int a = 0; a < 2; ++a) {
    rig.actuators[a].drive_rms_v = 0.5;
    for (int j = 0; j < 3; ++j) rig.actuators[a].coils[j].output_channel = 12 + 3 * a + j;
  }
  const std::string rig_path = dir.file("loopback-rig.json");
  metrack::io::write_rig_file(rig_path, rig);
  const std::string out = dir.file("latency.h5");
  const auto rec = run("record --device portaudio:pulse --host-api ALSA --rig " + rig_path +
                       " --duration 4 --out " + out);
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  EXPECT_NE(rec.output.find("device: input latency "), std::string::npos) << rec.output;
  EXPECT_NE(rec.output.find(" input overflows, "), std::string::npos) << rec.output;

  const metrack::io::SessionReader reader(out);
  ASSERT_TRUE(reader.device_stats().has_value());
  const auto& d = *reader.device_stats();
  std::printf(
      "  latency in %.4f s, out %.4f s, loopback offset %.1f samples, %lld overflows, "
      "%lld underflows, %lld dropped frames\n",
      d.input_latency_s, d.output_latency_s, d.loopback_offset_samples,
      static_cast<long long>(d.input_overflows), static_cast<long long>(d.output_underflows),
      static_cast<long long>(d.dropped_frames));
  // Plausible: positive, and within a few times the 0.1 s asked for.
  EXPECT_GT(d.input_latency_s, 0.0);
  EXPECT_LT(d.input_latency_s, 1.0);
  EXPECT_GT(d.output_latency_s, 0.0);
  EXPECT_LT(d.output_latency_s, 1.0);
  ASSERT_TRUE(std::isfinite(d.loopback_offset_samples));
  EXPECT_GT(d.loopback_offset_samples, 0.0);
  EXPECT_LT(d.loopback_offset_samples, 2.0 * 48000.0);
  EXPECT_GE(d.input_overflows, 0);
  EXPECT_GE(d.output_underflows, 0);
  EXPECT_GE(d.dropped_frames, 0);

  // Coil 0's carrier on its shunt input (12): silent at sample 0, then the
  // 50 ms raised cosine: it reaches half the amplitude 25 ms after it starts
  // (a step would within a carrier period, 7 samples). The null sink drops
  // the first few hundred samples a stream plays (seen: the captured fade-in
  // begins 300-500 samples in), so more than 5 ms is asked; later full amplitude.
  const std::int64_t n = reader.raw_frame_count();
  const int K = reader.layout().input_channels;
  ASSERT_GT(n, 48000);
  std::vector<float> raw(static_cast<std::size_t>(n) * K);
  ASSERT_EQ(reader.read_raw(0, n, raw.data()), n);
  const auto x = [&](std::int64_t i) {
    return std::abs(raw[static_cast<std::size_t>(i) * K + 12]);
  };
  const double amp = std::sqrt(2.0) * 0.5 / rig.output_full_scale_v;
  EXPECT_LT(x(0), 1e-3 * amp) << "the recording starts with the carrier on";
  std::int64_t onset = -1;
  for (std::int64_t i = 0; i < n && onset < 0; ++i)
    if (x(i) > 1e-3 * amp) onset = i;
  ASSERT_GT(onset, 0);
  std::int64_t half = -1;
  for (std::int64_t i = onset; i < n && half < 0; ++i)
    if (x(i) > 0.5 * amp) half = i;
  float later = 0.0f;
  for (std::int64_t i = onset + 4800; i < std::min(n, onset + 9600); ++i)
    later = std::max(later, x(i));
  std::printf("  fade-in: onset at sample %lld, half the amplitude %lld samples later, %.4f "
              "100 ms on (amplitude %.4f)\n",
              static_cast<long long>(onset), static_cast<long long>(half - onset), later, amp);
  ASSERT_GT(half, onset);
  EXPECT_GT(half - onset, 240) << "a step, not a fade-in";
  EXPECT_NEAR(later / amp, 1.0, 0.01);
}

// A Helmholtz sweep on an audio interface: by default only the Helmholtz coil
// plays (the rig's coil outputs are silent, no coil alarm is raised) and the
// session says so in /stimulus; --coils-on keeps the carriers on and says that.
TEST_F(PulseRecordCli, AHelmholtzSweepSwitchesTheCoilsOffUnlessAskedAndStoresItsStimulus) {
  metrack::Rig rig = metrack::sim::default_rig();
  for (int a = 0; a < 2; ++a) {
    rig.actuators[a].drive_rms_v = 0.5;
    for (int j = 0; j < 3; ++j) rig.actuators[a].coils[j].output_channel = 12 + 3 * a + j;
  }
  const std::string rig_path = dir.file("loopback-rig.json");
  metrack::io::write_rig_file(rig_path, rig);
  const double shunt_amp = std::sqrt(2.0) * 0.5 / rig.output_full_scale_v;
  for (const bool coils_on : {false, true}) {
    const std::string out = dir.file(coils_on ? "on.h5" : "off.h5");
    const auto rec = run("record --device portaudio:pulse --host-api ALSA --rig " + rig_path +
                         " --helmholtz-output 18 --helmholtz-noise-rms 0.1" +
                         (coils_on ? " --coils-on" : "") + " --duration 3 --out " + out);
    ASSERT_EQ(rec.exit_code, 0) << rec.output;
    EXPECT_NE(
        rec.output.find(coils_on ? "the rig's coils driven (--coils-on)" : "the rig's coils off"),
        std::string::npos)
        << rec.output;
    EXPECT_EQ(rec.output.find("coil alarm"), std::string::npos) << rec.output;
    const metrack::io::SessionReader reader(out);
    ASSERT_TRUE(reader.layout().stimulus.has_value());
    EXPECT_EQ(reader.layout().stimulus->coils_driven, coils_on);
    EXPECT_EQ(reader.layout().stimulus->helmholtz_output_channel, 18);
    EXPECT_EQ(reader.layout().stimulus->helmholtz_noise_rms_v, 0.1);
    // A sweep keeps every device channel: the reference magnetometer sits on
    // an input the rig does not name.
    const int K = reader.layout().input_channels;
    ASSERT_GE(K, 19);
    const std::int64_t n = reader.raw_frame_count();
    std::vector<float> raw(static_cast<std::size_t>(n) * K);
    ASSERT_EQ(reader.read_raw(0, n, raw.data()), n);
    float shunt = 0.0f, noise = 0.0f;
    for (std::int64_t i = 0; i < n; ++i) {
      shunt = std::max(shunt, std::abs(raw[static_cast<std::size_t>(i) * K + 12]));
      noise = std::max(noise, std::abs(raw[static_cast<std::size_t>(i) * K + 18]));
    }
    std::printf("  coils %s: largest sample on shunt input 12 %.4f, on input 18 %.4f\n",
                coils_on ? "on" : "off", shunt, noise);
    EXPECT_GT(noise, 0.05f) << "the Helmholtz noise did not come back on input 18";
    if (coils_on)
      EXPECT_NEAR(shunt / shunt_amp, 1.0, 0.01);
    else
      EXPECT_EQ(shunt, 0.0f);
  }
}

// The sound server dies in the middle of a session (an interface unplugged):
// one message, and the session is closed with what came before.
TEST_F(PulseRecordCli, AudioServerDyingMidSessionEndsItCleanly) {
  metrack::Rig rig = metrack::sim::default_rig();
  for (auto& a : rig.actuators) a.drive_rms_v = 0.3;
  const std::string rig_path = dir.file("rig.json");
  metrack::io::write_rig_file(rig_path, rig);
  const std::string out = dir.file("unplugged.h5");
  std::thread killer([&] {
    // Long enough for the streams to run (they start within ~2 s here).
    std::this_thread::sleep_for(std::chrono::seconds(4));
    server_.kill_server();
  });
  const auto r = run("record --device portaudio:pulse --rig " + rig_path + " --out " + out);
  killer.join();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("the recording ended early: portaudio:pulse: stream stopped"),
            std::string::npos)
      << r.output;
  const metrack::io::SessionReader reader(out);
  EXPECT_TRUE(reader.closed_cleanly());
  EXPECT_EQ(reader.end_reason().rfind("portaudio:pulse: stream stopped", 0), 0u)
      << reader.end_reason();
  EXPECT_GT(reader.frame_count(), static_cast<std::int64_t>(1.0 * kFrameRateHz));
}

}  // namespace
