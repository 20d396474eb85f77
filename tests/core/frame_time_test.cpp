// The one time base (core/frame_time.h): DESIGN 2 step 5 and its inverse.
#include "core/frame_time.h"

#include <gtest/gtest.h>

#include "core/sim/hardware.h"

namespace metrack {
namespace {

TEST(FrameTime, TheFirstEstimateIsAtTheMeanSampleTimeOfItsWindow) {
  // Window of L = 1920 samples ending at 2048: samples 128 ... 2047, mean 1087.5.
  EXPECT_DOUBLE_EQ(window_time_s(2048, 1920, 48000.0), 1087.5 / 48000.0);
  EXPECT_NEAR(window_time_s(2048, 1920, 48000.0), 0.022656, 5e-7);  // the distances TSV's first row
  const Rig rig = sim::default_rig();
  EXPECT_DOUBLE_EQ(frame_time_s(3, rig), window_time_s(2048, 1920, 48000.0));
}

TEST(FrameTime, FrameAtTimeInvertsFrameTime) {
  const Rig rig = sim::default_rig();
  for (std::int64_t k : {0, 1, 3, 4, 1000, 56249}) {
    EXPECT_EQ(frame_at_time(frame_time_s(k, rig), rig), k);
    // Anything within half a frame period of a frame's time is that frame.
    const double half_s = 0.49 * rig.frame_size / rig.sample_rate_hz;
    EXPECT_EQ(frame_at_time(frame_time_s(k, rig) + half_s, rig), k);
    EXPECT_EQ(frame_at_time(frame_time_s(k, rig) - half_s, rig), k);
  }
}

}  // namespace
}  // namespace metrack
