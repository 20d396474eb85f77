// ChannelHealth: SNR from spectra, phase residual and clipping over windows.
#include "io/live/channel_health.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/sim/hardware.h"
#include "core/units.h"

namespace metrack::io {
namespace {

// ---- SNR -------------------------------------------------------------------

TEST(ChannelHealth, SnrOfACarrierInWhiteNoiseIsItsMatchedFilterSnr) {
  const Rig rig = sim::default_rig();
  ChannelHealth health(rig, rig.required_input_channels());
  const int element = 4;  // S1.y
  const int ch = health.element_channel(element);
  const int coil = 2;
  const double f = health.carrier_hz(coil);
  SpectrumConfig sc = spectrum_config_for(rig);
  sc.segment_length = 32768;
  sc.average_s = 4.0;
  SpectrumMonitor spectra(sc);
  spectra.set_channels(health.monitored_channels());
  constexpr double kAmplitude = 1e-3, kSigma = 1e-3;
  const int channels = rig.required_input_channels();
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, kSigma);
  std::vector<float> frame(static_cast<std::size_t>(512) * channels);
  for (int k = 0; k < 400; ++k) {
    for (int i = 0; i < 512; ++i) {
      const double t = (k * 512.0 + i) / rig.sample_rate_hz;
      for (int c = 0; c < channels; ++c) frame[static_cast<std::size_t>(i * channels + c)] = 0.0f;
      frame[static_cast<std::size_t>(i * channels + ch)] =
          static_cast<float>(kAmplitude * std::cos(kTwoPi * f * t) + noise(rng));
    }
    spectra.push(frame.data(), 512, channels);
  }
  ASSERT_TRUE(spectra.compute());
  health.update_snr(spectra);
  // A^2/2 over the noise in the matched filter's bandwidth fs/L.
  const double n0 = 2.0 * kSigma * kSigma / rig.sample_rate_hz;
  const double expected_db =
      10.0 * std::log10(0.5 * kAmplitude * kAmplitude / (n0 * rig.sample_rate_hz / rig.matched_filter_length));
  EXPECT_NEAR(health.snr_db(element, coil), expected_db, 1.0);
  // The other carriers are absent on this channel: not above the noise.
  EXPECT_LT(health.snr_db(element, 0), 3.0);
  // A silent channel has no noise floor to measure against.
  EXPECT_TRUE(std::isnan(health.snr_db(0, coil)));
}

// ---- phase residual and clipping ------------------------------------------

TEST(ChannelHealth, PhaseResidualIsTheRmsOverValidFramesOfTheWindow) {
  const Rig rig = sim::default_rig();
  const int channels = rig.required_input_channels();
  ChannelHealth health(rig, channels, /*residual_window_s=*/1.0, /*clip_window_s=*/1.0);
  PipelineOptions po;
  po.input_channel_count = channels;
  FrameResult r = FramePipeline(rig, po).make_result();
  r.window_full = true;
  const int S = static_cast<int>(rig.sensors.size());
  const int pair = 1 * S + 2;  // A1-S2
  EXPECT_TRUE(std::isnan(health.phase_residual_rms_deg(3 * 2 + 1, rig.coil_index(1, 0))));
  const int window = static_cast<int>(std::lround(rig.sample_rate_hz / rig.frame_size));  // 1 s of frames
  double sum_sq = 0.0;
  int valid = 0;
  for (int k = 0; k < window + 20; ++k) {  // the first 20 frames slide out again
    for (auto& p : r.pairs) p.valid = false;
    r.pairs[pair].valid = (k % 2) == 0;
    const double deg = k % 4 == 0 ? 3.0 : -4.0;
    r.pairs[pair].field.phase_residual_rad(1, 0) = deg * kPi / 180.0;
    if (k >= 20 && r.pairs[pair].valid) {
      sum_sq += deg * deg;
      ++valid;
    }
    r.pairs[pair].field.phase_residual_rms_rad = 2.0 * kPi / 180.0;
    std::fill(r.channel_clipped.begin(), r.channel_clipped.end(), 0);
    r.channel_clipped[5] = k >= 20 && k < 30;
    health.push(r);
  }
  // Valid frames alternate 3 and -4 degrees: the RMS over those in the window.
  ASSERT_GT(valid, 40);
  EXPECT_NEAR(health.phase_residual_rms_deg(3 * 2 + 1, rig.coil_index(1, 0)), std::sqrt(sum_sq / valid), 1e-9);
  EXPECT_NEAR(health.pair_phase_residual_rms_deg(pair), 2.0, 1e-9);
  EXPECT_TRUE(std::isnan(health.pair_phase_residual_rms_deg(0)));
  EXPECT_EQ(health.clipped_frames(5), 10);
  EXPECT_EQ(health.clipped_frames(4), 0);
  // The window slides: ten more clean frames and the clipping is gone.
  r.channel_clipped[5] = 0;
  for (int k = 0; k < 10; ++k) health.push(r);
  EXPECT_EQ(health.clipped_frames(5), 0);
  EXPECT_EQ(health.element_name(7), "S2.y");
  EXPECT_EQ(health.coil_name(4), "A1.y");
}

}  // namespace
}  // namespace metrack::io
