// The Pose view's quality columns (ui/live/pose_panel.h): a frame result's bound and error
// estimate shown per pair in degrees and mm, with tooltips that say what they are; a pair without
// a pose shows none. The engine's wiring is in live_workspace_test.cpp.
#include "ui/live/pose_panel.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/sim/hardware.h"

namespace metrack::ui {
namespace {

FrameResult posed_result(const Rig& rig) {
  FrameResult r;
  r.pairs.resize(static_cast<std::size_t>(rig.pair_count()));
  PairResult& p = r.pairs[1];
  p.valid = true;
  p.distance_m = 0.281;
  p.phase_source = PhaseSource::kRig;
  p.pose_valid = true;
  p.pose.distance_m = 0.281;
  p.pose.direction = Eigen::Vector3d(0.6, 0.0, 0.8);
  p.pose.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.pose_quality.valid = true;
  p.pose_quality.bound_angle_rad = 0.02967;     // 1.70 degrees
  p.pose_quality.bound_position_m = 0.00444;    // 4.4 mm
  p.pose_quality.estimate_angle_rad = 0.05236;  // 3.00 degrees
  p.pose_quality.estimate_position_m = 0.01234;
  return r;
}

TEST(PosePanel, ShowsEachPairsBoundAndErrorEstimateInDegreesAndMillimetres) {
  const Rig rig = sim::default_rig();
  PosePanel panel(rig);
  panel.show(posed_result(rig));
  EXPECT_EQ(panel.posedPairs(), 1);
  EXPECT_EQ(panel.cellText(1, 9), "1.70°\n4.4 mm");
  EXPECT_EQ(panel.cellText(1, 10), "3.00°\n12.3 mm");
  // A pair without a pose has no quality either.
  EXPECT_EQ(panel.cellText(0, 9), "—");
  EXPECT_EQ(panel.cellText(0, 10), "—");
}

TEST(PosePanel, TheQualityColumnsSayWhatTheyAre) {
  const Rig rig = sim::default_rig();
  PosePanel panel(rig);
  panel.show(posed_result(rig));
  EXPECT_TRUE(panel.headerToolTip(9).contains("Cramér–Rao bound"));
  EXPECT_TRUE(panel.headerToolTip(9).contains("root mean square"));
  EXPECT_TRUE(panel.headerToolTip(10).contains("reduced chi-square"));
  EXPECT_TRUE(panel.headerToolTip(10).contains("not a guarantee"));
  for (int p = 0; p < rig.pair_count(); ++p) {
    EXPECT_EQ(panel.cellToolTip(p, 9), panel.headerToolTip(9));
    EXPECT_EQ(panel.cellToolTip(p, 10), panel.headerToolTip(10));
  }
}

TEST(PosePanel, APoseWithoutANoiseEstimateShowsNoQualityAndACalibratedPairSaysSo) {
  const Rig rig = sim::default_rig();
  PosePanel panel(rig);
  FrameResult r = posed_result(rig);
  r.pairs[1].pose_quality = {};
  r.pairs[1].phase_source = PhaseSource::kCalibration;
  r.pairs[1].pose_calibrated = true;
  panel.show(r);
  EXPECT_EQ(panel.posedPairs(), 1);
  EXPECT_EQ(panel.cellText(1, 0), "rig, pose calibrated");
  EXPECT_EQ(panel.cellText(1, 9), "n/a");
  EXPECT_EQ(panel.cellText(1, 10), "n/a");
  // A calibration without a pose map still gives no pose.
  r.pairs[1].pose_calibrated = false;
  r.pairs[1].pose_valid = false;
  panel.show(r);
  EXPECT_EQ(panel.cellText(1, 0), "calibration: no pose");
  EXPECT_EQ(panel.cellText(1, 9), "—");
}

}  // namespace
}  // namespace metrack::ui
