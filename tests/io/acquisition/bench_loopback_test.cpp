// The characterization bench through a real audio path (issue 10): PortAudio
// plays the Helmholtz noise into a PulseAudio null sink whose monitor brings
// it back on both the "ME" and the "reference" input (ALSA device benchloop,
// tests/support/pulse_loopback.sh). With identical signals the transfer
// function is the scaling alone, |H| = S_ref x fs_ME / fs_ref, flat, with
// coherence 1; the reference's ASD is what the commanded level gives.
#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "io/acquisition/bench.h"
#include "io/device/portaudio_backend.h"
#include "tests/io/device/pulse_server.h"

namespace metrack::io {
namespace {

using namespace std::chrono_literals;

TEST(BenchLoopback, NoiseLoopedToBothInputsIsFlatWithFullCoherence) {
  test::PulseLoopbackServer server(24);
  if (server.unavailable()) GTEST_SKIP() << server.problem();
  ASSERT_TRUE(server.running()) << server.problem();
  // This program links PortAudio (metrack_io): the bench opens it directly.
  use_portaudio_backend(linked_portaudio_backend());

  BenchSourceOptions source;
  source.kind = BenchSourceKind::kAudioInterface;
  source.host_api = "ALSA";
  source.device_name = "benchloop";
  source.noise_output_channel = 0;
  source.sensor_input_channel = 0;
  source.reference_input_channel = 1;
  source.input_channels = 2;  // benchloop's capture source has two
  BenchSetup setup;
  setup.reference_sensitivity_v_per_t = 2e4;
  setup.sensor_full_scale_v = 0.5;
  setup.reference_full_scale_v = 2.0;
  setup.noise_rms_v = 0.1;
  setup.segment_s = 1.0;  // 1 Hz bins: 15 averages in 8 s
  Bench bench;
  bench.open(source, setup);
  bench.start();
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (bench.status().seconds < 8.5 && std::chrono::steady_clock::now() < deadline) {
    ASSERT_EQ(bench.poll().kind, BenchEvent::Kind::kNone);
    std::this_thread::sleep_for(50ms);
  }
  const characterization::CharacterizationSnapshot snap = bench.stop();
  ASSERT_GE(snap.frames, static_cast<std::size_t>(8 * 48000));
  EXPECT_EQ(bench.status().dropped_frames, 0u);

  const double expected_db = 20.0 * std::log10(2e4 * 0.5 / 2.0);
  const auto& t = snap.transfer;
  double worst_db = 0.0, worst_phase_deg = 0.0, min_coherence = 1.0, sum_asd2 = 0.0;
  int bins = 0;
  for (std::size_t k = 0; k < t.frequency_hz.size(); ++k) {
    if (t.frequency_hz[k] < 7300.0 || t.frequency_hz[k] > 7900.0) continue;
    worst_db =
        std::max(worst_db, std::abs(20.0 * std::log10(std::abs(t.h_v_per_t[k])) - expected_db));
    worst_phase_deg = std::max(worst_phase_deg, std::abs(std::arg(t.h_v_per_t[k])) * 180.0 / M_PI);
    min_coherence = std::min(min_coherence, t.coherence[k]);
    sum_asd2 += t.asd_v_t_per_rthz[k] * t.asd_v_t_per_rthz[k];
    ++bins;
  }
  std::printf("  |H| within %.2g dB of %.2f dB, phase within %.2g deg, min coherence %.6f\n",
              worst_db, expected_db, worst_phase_deg, min_coherence);
  EXPECT_LT(worst_db, 0.1);
  EXPECT_GT(min_coherence, 0.99);
  EXPECT_LT(worst_phase_deg, 1.0);
  // 0.1 V rms of 6-9 kHz noise at the reference input's 2 V full scale: 0.2 V
  // rms over 3 kHz, i.e. 0.2/sqrt(3000) V/sqrt(Hz), over S_ref in tesla.
  const double expected_asd = 0.2 / std::sqrt(3000.0) / 2e4;
  EXPECT_NEAR(std::sqrt(sum_asd2 / bins) / expected_asd, 1.0, 0.1);
}

}  // namespace
}  // namespace metrack::io
