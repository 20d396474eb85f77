// CoilMonitor: RMS from the peak phasor, nominal from the first seconds, alarms.
#include "core/live/coil_monitor.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/sim/hardware.h"

namespace metrack::live {
namespace {

FrameResult frame_with(const Rig& rig, double peak_a) {
  FrameResult r;
  r.window_full = true;
  r.coil_current_a.assign(static_cast<std::size_t>(rig.coil_count()), std::polar(peak_a, 0.3));
  return r;
}

TEST(CoilMonitor, LearnsTheMedianThenFlagsOffBandAndSilentCoils) {
  const Rig rig = sim::default_rig();
  CoilMonitor m(rig);
  const double peak = 0.48 * std::sqrt(2.0);
  FrameResult r = frame_with(rig, peak);
  const int learn = static_cast<int>(std::lround(2.0 * 48000 / 512));
  for (int k = 0; k < learn - 1; ++k) {
    // One outlier frame must not move the median.
    r.coil_current_a[1] = std::polar(k == 3 ? 5.0 : peak, 0.0);
    m.push(r);
  }
  EXPECT_EQ(m.reading(0).state, CoilState::kLearning);
  EXPECT_FALSE(m.reading(0).alarm());
  m.push(r);
  EXPECT_NEAR(m.reading(1).nominal_rms_a, 0.48, 1e-12);
  EXPECT_NEAR(m.reading(0).rms_a, 0.48, 1e-12);
  for (int k = 0; k < 2; ++k) m.push(r);  // ok once it held for the debounce frames
  EXPECT_EQ(m.reading(0).state, CoilState::kOk);

  // +15 %: off band once it held for the debounce frames.
  r.coil_current_a[4] = std::polar(1.15 * peak, 0.0);
  r.coil_current_a[5] = std::polar(0.0, 0.0);
  m.push(r);
  EXPECT_FALSE(m.reading(4).alarm());  // one frame is not enough
  for (int k = 0; k < 3; ++k) m.push(r);
  EXPECT_EQ(m.reading(4).state, CoilState::kOffBand);
  EXPECT_NEAR(m.reading(4).deviation, 0.15, 1e-9);
  EXPECT_EQ(m.reading(5).state, CoilState::kSilent);
  EXPECT_TRUE(m.reading(5).alarm());
  EXPECT_EQ(m.describe(5), "A1.z open or silent: 0.0 mA (< 1 mA)");
  EXPECT_EQ(m.reading(3).state, CoilState::kOk);
  // +5 % is within the band.
  r.coil_current_a[4] = std::polar(1.05 * peak, 0.0);
  for (int k = 0; k < 3; ++k) m.push(r);
  EXPECT_EQ(m.reading(4).state, CoilState::kOk);
}

TEST(CoilMonitor, ACoilSilentFromTheStartLearnsItsNominalOnceItCarriesCurrent) {
  const Rig rig = sim::default_rig();
  CoilMonitor m(rig);
  FrameResult r = frame_with(rig, 0.5);
  r.coil_current_a[2] = 0.0;
  for (int k = 0; k < 400; ++k) m.push(r);
  EXPECT_EQ(m.reading(2).state, CoilState::kSilent);
  EXPECT_TRUE(std::isnan(m.reading(2).nominal_rms_a));
  r.coil_current_a[2] = 0.2;
  for (int k = 0; k < 400; ++k) m.push(r);
  EXPECT_NEAR(m.reading(2).nominal_rms_a, 0.2 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(m.reading(2).state, CoilState::kOk);
  // Frames whose window is still filling do not count.
  m.reset();
  r.window_full = false;
  m.push(r);
  EXPECT_EQ(m.reading(0).rms_a, 0.0);
}

}  // namespace
}  // namespace metrack::live
