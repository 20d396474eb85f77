// The tone level against closed forms: a cosine of amplitude A gives A (0 dBFS at full scale),
// whatever its phase, wherever it lies in the recording as long as it fills one window.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/units.h"
#include "core/wiring/tone_level.h"

namespace metrack::wiring {
namespace {

constexpr double kFs = 48000.0;
constexpr int kWindow = 4800;  // 0.1 s

// Round-off of float samples (24-bit mantissa) summed over 4800 samples.
constexpr double kFloatRelTol = 1e-6;

std::vector<float> cosine(int channels, int channel, std::int64_t frames, double f, double a,
                          double phase, std::int64_t from = 0, std::int64_t to = -1) {
  std::vector<float> x(static_cast<std::size_t>(frames * channels), 0.0f);
  if (to < 0) to = frames;
  for (std::int64_t n = from; n < to; ++n)
    x[static_cast<std::size_t>(n * channels + channel)] =
        static_cast<float>(a * std::cos(kTwoPi * f * static_cast<double>(n) / kFs + phase));
  return x;
}

TEST(ToneLevel, ACosineGivesItsAmplitudeAtAnyPhase) {
  for (const double phase : {0.0, 0.7, 2.0, -1.3}) {
    const auto x = cosine(1, 0, 14400, 7425.0, 0.25, phase);
    const double a = tone_amplitude(x.data(), 1, 0, 14400, 7425.0, kFs, kWindow);
    EXPECT_NEAR(a, 0.25, 0.25 * kFloatRelTol) << "phase " << phase;
  }
}

TEST(ToneLevel, AFullScaleSineIsZeroDbfsAndATenthIsMinusTwenty) {
  const auto full = cosine(1, 0, 9600, 7975.0, 1.0, 0.3);
  EXPECT_NEAR(to_dbfs(tone_amplitude(full.data(), 1, 0, 9600, 7975.0, kFs, kWindow)), 0.0, 1e-5);
  const auto tenth = cosine(1, 0, 9600, 7975.0, 0.1, 0.3);
  EXPECT_NEAR(to_dbfs(tone_amplitude(tenth.data(), 1, 0, 9600, 7975.0, kFs, kWindow)), -20.0,
              1e-5);
}

TEST(ToneLevel, ATonePresentForPartOfTheRecordingIsFoundAtFullLevel) {
  // 0.8 s recording, the tone only from 0.35 s to 0.5 s (one window and a half).
  const auto x = cosine(1, 0, 38400, 7525.0, 0.05, 1.0, 16800, 24000);
  EXPECT_NEAR(tone_amplitude(x.data(), 1, 0, 38400, 7525.0, kFs, kWindow), 0.05,
              0.05 * 1e-3);  // within a quarter-hop of the best window: < 0.1 % off
}

TEST(ToneLevel, TheNeighbouringCarrierFiftyHertzAwayLeaksLessThanSixtyDb) {
  const auto x = cosine(1, 0, 14400, 7475.0, 1.0, 0.2);
  const double leak = tone_amplitude(x.data(), 1, 0, 14400, 7425.0, kFs, kWindow);
  EXPECT_LT(to_dbfs(leak), -60.0);
}

TEST(ToneLevel, ReadsOnlyItsOwnChannelOfAnInterleavedRecording) {
  const auto x = cosine(4, 2, 9600, 7625.0, 0.3, 0.0);
  EXPECT_NEAR(tone_amplitude(x.data(), 4, 2, 9600, 7625.0, kFs, kWindow), 0.3, 0.3 * kFloatRelTol);
  EXPECT_EQ(tone_amplitude(x.data(), 4, 1, 9600, 7625.0, kFs, kWindow), 0.0);
  EXPECT_EQ(peak_abs(x.data(), 4, 1, 9600), 0.0);
  EXPECT_NEAR(peak_abs(x.data(), 4, 2, 9600), 0.3, 1e-7);
}

TEST(ToneLevel, DigitalZeroIsMinusInfinityAndEmptyInputIsZero) {
  const std::vector<float> zeros(4800 * 2, 0.0f);
  EXPECT_EQ(tone_amplitude(zeros.data(), 2, 0, 4800, 7425.0, kFs, kWindow), 0.0);
  EXPECT_EQ(to_dbfs(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(tone_amplitude(zeros.data(), 2, 0, 0, 7425.0, kFs, kWindow), 0.0);
  EXPECT_EQ(tone_amplitude(zeros.data(), 2, 5, 4800, 7425.0, kFs, kWindow), 0.0);
}

}  // namespace
}  // namespace metrack::wiring
