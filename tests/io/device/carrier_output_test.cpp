// What the PortAudio device plays, without sound hardware.
#include "io/device/carrier_output.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "core/error.h"
#include "core/sim/hardware.h"
#include "core/units.h"
#include "io/device/device_list.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

constexpr double kFs = 48000.0;
// float32 output of values <= 1: half an ulp at 1.0 is 6e-8; cos() of a
// reduced double phase adds nothing visible.
constexpr double kFloatTol = 2e-7;

// Outputs of 1 V full scale, so drive volts are full-scale units (the
// simulated rig's own outputs reach 2 V).
Rig quiet_rig() {
  Rig rig = sim::default_rig();
  rig.output_full_scale_v = 1.0;
  rig.actuators[0].drive_rms_v = 0.5;
  rig.actuators[1].drive_rms_v = 0.25;
  return rig;
}

std::vector<float> render_in_blocks(CarrierOutput& out, int frames, std::vector<int> blocks) {
  std::vector<float> y(static_cast<std::size_t>(frames) * out.output_channels());
  int done = 0;
  for (std::size_t b = 0; done < frames; ++b) {
    const int n = std::min(blocks[b % blocks.size()], frames - done);
    out.render(y.data() + static_cast<std::size_t>(done) * out.output_channels(), n);
    done += n;
  }
  return y;
}

TEST(CarrierOutput, EveryCoilPlaysItsCosineOnItsChannelAndTheRestIsSilent) {
  const Rig rig = quiet_rig();
  CarrierOutput out(rig, 24, 0.05);
  const int frames = 9600;
  const std::vector<float> y = render_in_blocks(out, frames, {frames});
  for (int n = 2400; n < frames; ++n)
    for (int ch = 0; ch < 24; ++ch) {
      double want = 0.0;
      if (ch < 6) {
        const Coil& c = rig.actuators[ch / 3].coils[ch % 3];
        const double a = std::sqrt(2.0) * rig.actuators[ch / 3].drive_rms_v;
        want = a * std::cos(kTwoPi * c.frequency_hz * n / kFs);
      }
      ASSERT_NEAR(y[static_cast<std::size_t>(n) * 24 + ch], want, kFloatTol)
          << "sample " << n << " channel " << ch;
    }
}

TEST(CarrierOutput, BlocksOfAnySizeJoinWithoutASeam) {
  const Rig rig = quiet_rig();
  CarrierOutput whole(rig, 8, 0.05), pieces(rig, 8, 0.05);
  const int frames = 20000;
  const std::vector<float> a = render_in_blocks(whole, frames, {frames});
  const std::vector<float> b = render_in_blocks(pieces, frames, {1, 7, 512, 333, 64, 1024, 5});
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], kFloatTol) << i;
}

TEST(CarrierOutput, CarriersOfTheDefaultRigRepeatExactly) {
  CarrierOutput out(quiet_rig(), 6, 0.05);
  // 7425 Hz / 48 kHz = 99/640, 7475/48000 = 299/1920, 7625/48000 = 61/384...: the phase is
  // computed from the counter modulo these, exact at any run length.
  const std::vector<SampleIndex> expected = {640, 1920, 1920, 640, 384, 1920};
  ASSERT_EQ(out.carriers().size(), 6u);
  for (std::size_t c = 0; c < 6; ++c) EXPECT_EQ(out.carriers()[c].period, expected[c]) << c;
}

TEST(CarrierOutput, FadeInIsARaisedCosineAndFadeOutEndsInSilence) {
  const Rig rig = quiet_rig();
  CarrierOutput out(rig, 6, 0.05);
  ASSERT_EQ(out.fade_samples(), 2400);
  std::vector<float> y = render_in_blocks(out, 4800, {256});
  const double a = std::sqrt(2.0) * 0.5;
  for (int n = 0; n < 2400; ++n) {
    const double g = 0.5 * (1.0 - std::cos(kPi * n / 2400.0));
    ASSERT_NEAR(y[static_cast<std::size_t>(n) * 6], g * a * std::cos(kTwoPi * 7425.0 * n / kFs),
                kFloatTol)
        << n;
  }
  EXPECT_FALSE(out.faded_out());
  out.request_fade_out();
  std::vector<float> tail = render_in_blocks(out, 4800, {100});
  EXPECT_TRUE(out.faded_out());
  for (int k = 0; k < 4800; ++k) {
    const SampleIndex n = 4800 + k;
    const double g = k < 2400 ? 0.5 * (1.0 + std::cos(kPi * k / 2400.0)) : 0.0;
    ASSERT_NEAR(tail[static_cast<std::size_t>(k) * 6],
                g * a * std::cos(kTwoPi * 7425.0 * static_cast<double>(n) / kFs), kFloatTol)
        << k;
  }
  // After a restart: sample 0 again, fade-in again.
  out.restart();
  EXPECT_FALSE(out.faded_out());
  std::vector<float> again = render_in_blocks(out, 4800, {4800});
  for (std::size_t i = 0; i < y.size(); ++i) ASSERT_NEAR(again[i], y[i], kFloatTol) << i;
}

TEST(CarrierOutput, StopDuringTheFadeInHasNoStep) {
  CarrierOutput out(quiet_rig(), 6, 0.05);
  std::vector<float> head = render_in_blocks(out, 1000, {1000});
  out.request_fade_out();
  std::vector<float> tail = render_in_blocks(out, 3000, {3000});
  EXPECT_TRUE(out.faded_out());
  // The envelope is the product of both fades: continuous, below both.
  double largest_step = 0.0;
  float prev = head[999 * 6];
  for (int k = 0; k < 3000; ++k) {
    largest_step = std::max(largest_step, static_cast<double>(std::abs(tail[k * 6] - prev)));
    prev = tail[k * 6];
  }
  // One sample of a 7425 Hz cosine at this level moves by at most ~0.7 * 2 pi f / fs.
  EXPECT_LT(largest_step, 0.71 * kTwoPi * 7425.0 / kFs);
  for (int k = 2400; k < 3000; ++k) ASSERT_EQ(tail[k * 6], 0.0f);
}

TEST(CarrierOutput, ZeroFadeStartsAtFullAmplitude) {
  CarrierOutput out(quiet_rig(), 6, 0.0);
  std::vector<float> y = render_in_blocks(out, 10, {10});
  EXPECT_NEAR(y[0], std::sqrt(2.0) * 0.5, kFloatTol);
  out.request_fade_out();
  std::vector<float> z = render_in_blocks(out, 10, {10});
  for (float v : z) EXPECT_EQ(v, 0.0f);
  EXPECT_TRUE(out.faded_out());
}

TEST(CarrierOutput, HelmholtzNoiseIsSeededBandLimitedAndScaled) {
  HelmholtzNoiseConfig noise;
  noise.output_channel = 7;
  noise.rms_v = 0.2;
  noise.seed = 3;
  Rig rig = quiet_rig();
  rig.output_full_scale_v = 2.0;  // 0.2 V is 0.1 of full scale
  rig.actuators[0].drive_rms_v = 1.0;
  CarrierOutput a(rig, 8, 0.0, noise), b(rig, 8, 0.0, noise);
  noise.seed = 4;
  CarrierOutput c(rig, 8, 0.0, noise);
  const int frames = 96000;
  const std::vector<float> ya = render_in_blocks(a, frames, {512});
  const std::vector<float> yb = render_in_blocks(b, frames, {999});
  const std::vector<float> yc = render_in_blocks(c, frames, {512});
  double sum2 = 0.0, diff = 0.0;
  for (int n = 0; n < frames; ++n) {
    const float v = ya[static_cast<std::size_t>(n) * 8 + 7];
    ASSERT_EQ(v, yb[static_cast<std::size_t>(n) * 8 + 7]) << "same seed, same noise: " << n;
    diff = std::max(diff, static_cast<double>(std::abs(v - yc[static_cast<std::size_t>(n) * 8 + 7])));
    sum2 += static_cast<double>(v) * v;
  }
  EXPECT_GT(diff, 0.01) << "another seed gives other noise";
  EXPECT_NEAR(std::sqrt(sum2 / frames), 0.1, 0.004);
  // Power 1.5 octaves and more outside the band, against the band: single DFT
  // bins (each scatters like chi-square with 2 degrees of freedom, hence sums),
  // Hann-windowed (a rectangular window leaks the band's power at -50 dB).
  auto power_at = [&](double f) {
    std::complex<double> s = 0.0;
    for (int n = 0; n < frames; ++n)
      s += (0.5 - 0.5 * std::cos(kTwoPi * n / frames)) *
           static_cast<double>(ya[static_cast<std::size_t>(n) * 8 + 7]) *
           std::polar(1.0, -kTwoPi * f * n / kFs);
    return std::norm(s);
  };
  double in_band = 0.0, out_band = 0.0;
  for (double f = 6500.0; f <= 8500.0; f += 250.0) in_band += power_at(f);
  for (double f : {1000.0, 2000.0, 2250.0, 15000.0, 17750.0, 20000.0})
    out_band += power_at(f);
  EXPECT_LT(10.0 * std::log10(out_band / in_band), -60.0);
}

TEST(CarrierOutput, RefusesWhatTheOutputCannotPlay) {
  using test::error_message;
  // default_rig's 1.2 V rms at 1 V full scale clips (at its own 2 V it does not).
  EXPECT_NO_THROW(CarrierOutput(sim::default_rig(), 6, 0.05));
  EXPECT_NE(error_message([] {
              Rig one_volt = sim::default_rig();
              one_volt.output_full_scale_v = 1.0;
              CarrierOutput(one_volt, 6, 0.05);
            }).find("actuators[0].drive_rms_v = 1.2 V rms (A0: coils A0.x, A0.y, A0.z on outputs "
                    "0, 1, 2) is a 1.697 V peak, above output_full_scale_v = 1 V"),
            std::string::npos);
  EXPECT_NE(error_message([] { CarrierOutput(quiet_rig(), 5, 0.05); })
                .find("actuators[1].coils[2].output_channel = 5"),
            std::string::npos);
  HelmholtzNoiseConfig noise;
  noise.output_channel = 2;
  EXPECT_NE(error_message([&] { CarrierOutput(quiet_rig(), 8, 0.05, noise); })
                .find("already a coil's output_channel"),
            std::string::npos);
  noise.output_channel = 8;
  EXPECT_NE(error_message([&] { CarrierOutput(quiet_rig(), 8, 0.05, noise); })
                .find("helmholtz output channel 8"),
            std::string::npos);
}

TEST(PortAudioSession, NestsAndTerminatesWithTheLast) {
  EXPECT_EQ(PortAudioSession::active_count(), 0);
  {
    PortAudioSession a;
    EXPECT_EQ(PortAudioSession::active_count(), 1);
    {
      PortAudioSession b;
      PortAudioSession c(std::move(b));
      EXPECT_EQ(PortAudioSession::active_count(), 2);
    }
    EXPECT_EQ(PortAudioSession::active_count(), 1);
  }
  EXPECT_EQ(PortAudioSession::active_count(), 0);
  // A fresh session after the last one ended works again.
  const std::vector<AudioDeviceEntry> devices = list_audio_devices();
  EXPECT_EQ(PortAudioSession::active_count(), 0);
  EXPECT_FALSE(format_device_list(devices).empty());
}

}  // namespace
}  // namespace metrack::io
