// ChannelHealth: SNR from spectra, phase residual and clipping over windows.
#include "core/live/channel_health.h"

#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "core/sim/hardware.h"
#include "core/sim/simulator.h"
#include "core/units.h"

namespace metrack::live {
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
      10.0 * std::log10(0.5 * kAmplitude * kAmplitude /
                        (n0 * rig.sample_rate_hz / rig.matched_filter_length));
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
  const int window =
      static_cast<int>(std::lround(rig.sample_rate_hz / rig.frame_size));  // 1 s of frames
  double sum_sq = 0.0;
  int valid = 0;
  for (int k = 0; k < window + 20; ++k) {  // the first 20 frames slide out again
    for (auto& p : r.pairs) p.valid = false;
    r.pairs[pair].valid = (k % 2) == 0;
    const double deg = k % 4 == 0 ? 3.0 : -4.0;
    r.pairs[pair].field.phase_residual_rad(1, 0) = deg * kPi / 180.0;
    at(r.pairs[pair].ratio, 1, 0) = {0.3, -0.4};  // equal weights: the plain RMS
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
  EXPECT_NEAR(health.phase_residual_rms_deg(3 * 2 + 1, rig.coil_index(1, 0)),
              std::sqrt(sum_sq / valid), 1e-9);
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

TEST(ChannelHealth, FramesNearAFieldNullCountLittleInTheResidual) {
  const Rig rig = sim::default_rig();
  const int channels = rig.required_input_channels();
  ChannelHealth health(rig, channels);
  PipelineOptions po;
  po.input_channel_count = channels;
  FrameResult r = FramePipeline(rig, po).make_result();
  r.window_full = true;
  for (int k = 0; k < 94; ++k) {
    PairResult& p = r.pairs[0];
    p.valid = true;
    // Strong frames at 2 degrees; one in ten passes a null: 1000x weaker, 80 degrees.
    const bool null = k % 10 == 0;
    at(p.ratio, 0, 0) = null ? std::complex<double>(1e-3, 0) : std::complex<double>(1.0, 0);
    p.field.phase_residual_rad(0, 0) = deg_to_rad(null ? 80.0 : 2.0);
    health.push(r);
  }
  // Unweighted, the RMS would be about 25 degrees.
  EXPECT_LT(health.phase_residual_rms_deg(0, 0), 2.1);
  EXPECT_GT(health.phase_residual_rms_deg(0, 0), 1.9);
}

// ---- verdicts: a healthy rig looks healthy, a faulty element does not -----

// Seconds of the simulated gait through the pipeline and the health spectra;
// `tamper` may change each block of raw samples before both see it.
ChannelHealth run_simulated_rig(
    double seconds, const std::function<void(float*, int frames, int channels)>& tamper = {},
    sim::SimulationConfig config = {}, const std::function<void(Rig&)>& edit_rig = {}) {
  sim::Simulator simulator(config);
  Rig rig = simulator.rig();
  if (edit_rig) edit_rig(rig);
  const int channels = simulator.channel_count();
  PipelineOptions po;
  po.input_channel_count = channels;
  FramePipeline pipeline(rig, po);
  FrameResult result = pipeline.make_result();
  ChannelHealth health(rig, channels);
  SpectrumMonitor spectra(health_spectrum_config(rig));
  spectra.set_channels(health.monitored_channels());
  std::vector<float> frame(static_cast<std::size_t>(rig.frame_size) * channels);
  const int frames = static_cast<int>(seconds * rig.sample_rate_hz / rig.frame_size);
  for (int k = 0; k < frames; ++k) {
    simulator.render(frame.data(), rig.frame_size);
    if (tamper) tamper(frame.data(), rig.frame_size, channels);
    pipeline.process_frame(frame.data(), result);
    health.push(result);
    spectra.push(frame.data(), rig.frame_size, channels);
  }
  EXPECT_TRUE(spectra.compute());
  health.update_snr(spectra);
  return health;
}

// Issue 9: the default simulated rig showed red cells ("under the noise") to a
// newcomer. Geometry (an element's axis across a coil's field) is not a fault.
class HealthyRig : public ::testing::TestWithParam<std::tuple<std::uint64_t, double>> {};

TEST_P(HealthyRig, HasNoVerdictButOk) {
  sim::SimulationConfig config;
  config.motion.seed = config.rig_seed = std::get<0>(GetParam());
  config.motion.speed_m_per_s = std::get<1>(GetParam());
  const ChannelHealth h = run_simulated_rig(12.0, {}, config);  // past the ~10 s of live phase learning
  int low_snr_cells = 0;
  for (int e = 0; e < h.element_count(); ++e) {
    const ElementStatus s = h.element_status(e);
    EXPECT_EQ(s.verdict, Verdict::kOk) << h.element_name(e) << ": " << s.text;
    for (int k = 0; k < h.carrier_count(); ++k) {
      EXPECT_NE(h.phase_verdict(e, k), Verdict::kWarn)
          << h.element_name(e) << " " << k << ": " << h.phase_residual_rms_deg(e, k) << " deg at "
          << h.snr_db(e, k) << " dB";
      EXPECT_NE(h.phase_verdict(e, k), Verdict::kBad) << h.element_name(e) << " " << k;
      low_snr_cells += h.snr_db(e, k) < 10.0;
    }
  }
  for (int p = 0; p < 8; ++p)
    EXPECT_EQ(h.pair_phase_verdict(p), Verdict::kOk)
        << p << ": " << h.pair_phase_residual_rms_deg(p);
  // The rig really has entries near a null: they are shown, just not as faults.
  EXPECT_GT(low_snr_cells, 2);
}

INSTANTIATE_TEST_SUITE_P(SeedsAndSpeeds, HealthyRig,
                         ::testing::Values(std::tuple{1u, 1.0}, std::tuple{2u, 0.5},
                                           std::tuple{3u, 1.0}));

TEST(ChannelHealth, ADeadElementIsAFaultAndOnlyIt) {
  const Rig rig = sim::default_rig();
  const int dead = 4;  // S1.y
  const int ch = rig.sensors[1].elements[1].input_channel;
  // Only the amplifier's own noise is left on the channel: 1e-6 full scale.
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 1e-6f);
  const ChannelHealth h = run_simulated_rig(3.0, [&](float* f, int frames, int channels) {
    for (int i = 0; i < frames; ++i) f[static_cast<std::size_t>(i * channels + ch)] = n(rng);
  });
  EXPECT_EQ(h.element_status(dead).verdict, Verdict::kBad) << h.element_status(dead).text;
  EXPECT_NE(h.element_status(dead).text.find("no signal"), std::string::npos)
      << h.element_status(dead).text;
  for (int e = 0; e < h.element_count(); ++e)
    if (e != dead) {
      EXPECT_EQ(h.element_status(e).verdict, Verdict::kOk)
          << h.element_name(e) << ": " << h.element_status(e).text;
    }
}

TEST(ChannelHealth, ADigitalZeroElementIsNotConnected) {
  const Rig rig = sim::default_rig();
  const int zero = 11;  // S3.z
  const int ch = rig.sensors[3].elements[2].input_channel;
  const ChannelHealth h = run_simulated_rig(3.0, [&](float* f, int frames, int channels) {
    for (int i = 0; i < frames; ++i) f[static_cast<std::size_t>(i * channels + ch)] = 0.0f;
  });
  const ElementStatus s = h.element_status(zero);
  EXPECT_EQ(s.verdict, Verdict::kBad) << s.text;
  EXPECT_NE(s.text.find("not connected"), std::string::npos) << s.text;
  EXPECT_NE(s.text.find(std::to_string(ch)), std::string::npos) << s.text;
  for (int e = 9; e < 11; ++e)  // its neighbours stay healthy
    EXPECT_EQ(h.element_status(e).verdict, Verdict::kOk)
        << h.element_name(e) << ": " << h.element_status(e).text;
}

TEST(ChannelHealth, ANodeThatHearsOnlyNoiseIsNoiseOnly) {
  const Rig rig = sim::default_rig();
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 1e-3f);  // -60 dBFS, no carrier
  const ChannelHealth h = run_simulated_rig(3.0, [&](float* f, int frames, int channels) {
    for (int i = 0; i < frames; ++i)
      for (const auto& e : rig.sensors[2].elements)
        f[static_cast<std::size_t>(i * channels + e.input_channel)] = n(rng);
  });
  for (int e = 6; e < 9; ++e) {
    const ElementStatus s = h.element_status(e);
    EXPECT_EQ(s.verdict, Verdict::kBad) << h.element_name(e) << ": " << s.text;
    EXPECT_NE(s.text.find("noise only"), std::string::npos) << s.text;
  }
}

TEST(ChannelHealth, ANoisyElementIsFlaggedByItsNoiseFloor) {
  const Rig rig = sim::default_rig();
  const int noisy = 9;  // S3.x
  const int ch = rig.sensors[3].elements[0].input_channel;
  std::mt19937 rng(4);
  std::normal_distribution<float> n(0.0f, 3e-3f);  // far above its 10 pT/sqrt(Hz) floor
  const ChannelHealth h = run_simulated_rig(3.0, [&](float* f, int frames, int channels) {
    for (int i = 0; i < frames; ++i) f[static_cast<std::size_t>(i * channels + ch)] += n(rng);
  });
  const ElementStatus s = h.element_status(noisy);
  EXPECT_NE(s.verdict, Verdict::kOk) << s.text;
  EXPECT_NE(s.text.find("noise"), std::string::npos) << s.text;
  for (int e = 0; e < h.element_count(); ++e)
    if (e != noisy) {
      EXPECT_EQ(h.element_status(e).verdict, Verdict::kOk)
          << h.element_name(e) << ": " << h.element_status(e).text;
    }
}

// A characterization that got an element's phases wrong (70 degrees): its
// entries sit far off their axis, and so does every pair with its node.
TEST(ChannelHealth, WrongCarrierPhasesInTheRigAreAFault) {
  sim::SimulationConfig config;
  config.rig_carrier_phases = true;  // absolute phases from the rig, as after characterization
  const int wrong = 0;   // S0.x
  const ChannelHealth h = run_simulated_rig(3.0, {}, config, [&](Rig& rig) {
    for (double& p : *rig.sensors[0].elements[0].carrier_phase_rad) p += deg_to_rad(70.0);
  });
  int bad_entries = 0;
  for (int k = 0; k < h.carrier_count(); ++k)
    bad_entries += h.phase_verdict(wrong, k) == Verdict::kBad;
  EXPECT_GE(bad_entries, 3);
  for (int e = 3; e < h.element_count(); ++e)
    for (int k = 0; k < h.carrier_count(); ++k)
      EXPECT_NE(h.phase_verdict(e, k), Verdict::kBad) << e << " " << k;
  // A0-S0 and A1-S0 (pairs 0 and 4) carry S0; the others do not.
  EXPECT_NE(h.pair_phase_verdict(0), Verdict::kOk) << h.pair_phase_residual_rms_deg(0);
  EXPECT_NE(h.pair_phase_verdict(4), Verdict::kOk) << h.pair_phase_residual_rms_deg(4);
  for (int p : {1, 2, 3, 5, 6, 7}) EXPECT_EQ(h.pair_phase_verdict(p), Verdict::kOk) << p;
}

}  // namespace
}  // namespace metrack::live
