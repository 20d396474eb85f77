// FrameQualityCounter on reason codes made by hand: valid frames per pair,
// dropped frames (every pair "NaN or Inf input"), coil alarms (stretches of
// "coil silent" in any pair), each counted as the definitions say.
#include "core/review/frame_quality.h"

#include <gtest/gtest.h>

#include <vector>

namespace metrack::review {
namespace {

constexpr auto kValid = static_cast<std::uint8_t>(0);
constexpr auto kNaN = static_cast<std::uint8_t>(InvalidReason::kNonFinite);
constexpr auto kSilent = static_cast<std::uint8_t>(InvalidReason::kCoilSilent);
constexpr auto kFilling = static_cast<std::uint8_t>(InvalidReason::kWindowFilling);

TEST(FrameQuality, CountsValidDroppedAndCoilAlarmsAsDefined) {
  // Frames of three pairs, one row each.
  const std::vector<std::vector<std::uint8_t>> frames = {
      {kFilling, kFilling, kFilling},  // window filling: not dropped, not valid
      {kValid, kValid, kValid},
      {kNaN, kNaN, kNaN},          // dropped
      {kNaN, kValid, kNaN},        // one pair valid: not dropped
      {kValid, kSilent, kValid},   // alarm 1 starts
      {kSilent, kSilent, kValid},  // still alarm 1
      {kValid, kValid, kValid},
      {kValid, kValid, kSilent},  // alarm 2
      {kNaN, kNaN, kNaN},         // dropped
  };
  FrameQualityCounter q(3);
  for (const auto& f : frames) q.add([&](std::size_t p) { return f[p]; });
  EXPECT_EQ(q.frames(), 9);
  EXPECT_EQ(q.valid_frames(), (std::vector<std::int64_t>{4, 4, 4}));
  EXPECT_EQ(q.dropped_frames(), 2);
  EXPECT_EQ(q.coil_alarms(), 2);
  EXPECT_EQ(q.coil_silent_frames(), 3);
  EXPECT_DOUBLE_EQ(q.valid_percent_all(), 100.0 * 12.0 / 27.0);
  // Nothing counted: no frames, 0 % (not NaN).
  EXPECT_DOUBLE_EQ(FrameQualityCounter(8).valid_percent_all(), 0.0);
}

}  // namespace
}  // namespace metrack::review
