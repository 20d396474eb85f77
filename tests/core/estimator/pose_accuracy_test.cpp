// The pose of the knee pairs against the simulator's truth and the Cramér–Rao bound
// (tests/support/pose_study.h; docs/results/accuracy.md#pose-bound): 20 s of gait at 1 m/s,
// the rig's (true) element phases. The targets: ideal hardware <= 0.5 degrees; noise only
// <= 2 degrees and <= 5 mm (medians), posed in >= 99 % of the valid frames; the default
// imperfections after the orientation calibration (core/calibration/pose_calibration.h,
// trained on a wand recording of the pair, evaluated on an independent gait) <= 3 degrees.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/estimator/field_smoother.h"
#include "tests/support/pose_study.h"
#include "tests/support/sim_fixture.h"

namespace metrack::test {
namespace {

TEST(PoseAccuracy, IdealHardwareWithinHalfADegree) {
  for (const auto& p : run_pose_study("none", sim::Scenario::kGait, 20.0)) {
    const auto s = summarize(estimate(p, PoseMethod::kPreciseWeighted), p.frames);
    EXPECT_LE(s.angle_median_deg, 0.5) << "A" << p.actuator << "-S" << p.sensor;
    EXPECT_GE(s.posed_share, 0.99);
  }
}

TEST(PoseAccuracy, NoiseOnlyWithinTwoDegreesFiveMillimetresAndAtTheBound) {
  const auto taps = estimator::lowpass_taps(8.0, 93.75, 40, 6.0);  // the precise smoothing
  const double factor = smoothing_variance_factor(taps, 512, 1920);
  for (const auto& p : run_pose_study("noise-only", sim::Scenario::kGait, 20.0)) {
    const std::string name = "A" + std::to_string(p.actuator) + "-S" + std::to_string(p.sensor);
    const auto s = summarize(estimate(p, PoseMethod::kPreciseWeighted), p.frames);
    EXPECT_LE(s.angle_median_deg, 2.0) << name;
    EXPECT_LE(s.position_median_mm, 5.0) << name;
    EXPECT_GE(s.posed_share, 0.99) << name;
    // The bound of the smoothed estimate, from the simulator's noise model: the estimator
    // is within 15 % of it (no unbiased estimator does much better), where the paper's
    // closed form is above it.
    std::vector<double> bound;
    for (std::size_t k = 0; k < p.frames.size(); k += 10) {
      const PoseBound b = pose_bound(p.frames[k].true_offset_m, p.frames[k].true_rotation, p.sigma_true);
      ASSERT_TRUE(b.valid);
      bound.push_back(rad_to_deg(scaled_bound(b, factor).orientation_median_rad));
    }
    const double b = quantile(bound, 0.5);
    EXPECT_LE(s.angle_median_deg, 1.15 * b) << name;
    EXPECT_GE(s.angle_median_deg, 0.85 * b) << name;
    const auto paper = summarize(estimate(p, PoseMethod::kPaper), p.frames);
    EXPECT_GT(paper.angle_median_deg, 1.3 * b) << name;
  }
}

TEST(PoseAccuracy, PipelinesWeightedPoseOnAStaticPoseReachesTheSingleFrameBound) {
  sim::SimulationConfig c = sim_config(sim::Scenario::kStatic, "noise-only");
  c.rig_carrier_phases = true;
  sim::Simulator simulator(c);
  PipelineOptions o = options_for(simulator);
  o.weighted_pose = true;
  FramePipeline weighted(simulator.rig(), o);
  o.weighted_pose = false;
  FramePipeline closed(simulator.rig(), o);
  const int n = simulator.rig().frame_size;
  std::vector<float> buffer(static_cast<std::size_t>(n) * simulator.channel_count());
  FrameResult rw = weighted.make_result(), rc = closed.make_result();
  std::vector<sim::NodePose> act, sen;
  const auto [a, s] = knee_pairs().front();
  const int index = a * static_cast<int>(simulator.rig().sensors.size()) + s;
  std::vector<double> err_w, err_c;
  PoseFrame truth;
  for (int f = 0; f < 900; ++f) {
    simulator.render(buffer.data(), n);
    weighted.process_frame(buffer.data(), rw);
    closed.process_frame(buffer.data(), rc);
    if (f < 70) continue;  // the noise probes' mean settles over 64 frames
    simulator.node_poses(rw.time_s, act, sen);
    truth.true_offset_m = act[a].orientation.transpose() * (sen[s].position_m - act[a].position_m);
    truth.true_rotation = (act[a].orientation.transpose() * sen[s].orientation).transpose();
    const PairResult& pw = rw.pairs[static_cast<std::size_t>(index)];
    const PairResult& pc = rc.pairs[static_cast<std::size_t>(index)];
    ASSERT_TRUE(pw.pose_valid && pc.pose_valid);
    err_w.push_back(rad_to_deg(pose_error(true, pw.pose.rotation, pw.pose.distance_m * pw.pose.direction, truth).angle_rad));
    err_c.push_back(rad_to_deg(pose_error(true, pc.pose.rotation, pc.pose.distance_m * pc.pose.direction, truth).angle_rad));
  }
  const double b = rad_to_deg(
      pose_bound(truth.true_offset_m, truth.true_rotation, true_field_noise(simulator, a, s)).orientation_median_rad);
  // Frames 40 ms long every 10.7 ms: 830 frames are ~220 independent ones, a median good to ~7 %.
  EXPECT_NEAR(quantile(err_w, 0.5), b, 0.15 * b);
  EXPECT_GT(quantile(err_c, 0.5), quantile(err_w, 0.5));
}

// The orientation calibration: each knee pair's map learnt from a wand recording (30 s: the
// slowest of its motions, 0.041 Hz in azimuth, covers most of a turn) with the rig seed of the
// gait, evaluated on the gait of another subject (seed 2). Both estimators reach <= 3 degrees
// with the default imperfections; on ideal hardware the map changes nothing (<= 0.5 degrees).
std::vector<PairSeries> calibrated_gait(const std::string& preset, double wand_s, double gait_s) {
  auto gait = run_pose_study(preset, sim::Scenario::kGait, gait_s, 2);
  for (auto& p : gait) {
    const auto wand = run_pose_study(preset, sim::Scenario::kWand, wand_s, 1, 1.0, {{p.actuator, p.sensor}});
    p.pose_map = calibration::fit_pose_map(pose_training(wand.front())).map;
  }
  return gait;
}

TEST(PoseAccuracy, DefaultImperfectionsAfterTheOrientationCalibrationWithinThreeDegrees) {
  for (auto& p : calibrated_gait("default", 30.0, 20.0)) {
    const std::string name = "A" + std::to_string(p.actuator) + "-S" + std::to_string(p.sensor);
    const auto precise = summarize(estimate(p, PoseMethod::kPreciseWeighted), p.frames);
    const auto paper = summarize(estimate(p, PoseMethod::kPaper), p.frames);
    EXPECT_LE(precise.angle_median_deg, 3.0) << name;
    EXPECT_LE(paper.angle_median_deg, 3.0) << name;
    EXPECT_GE(precise.posed_share, 0.99) << name;
    EXPECT_GE(paper.posed_share, 0.99) << name;
    // Without the map the same frames are far off (5 and 11 degrees): the map is what helps.
    const calibration::PoseMap map = p.pose_map;
    p.pose_map = {};
    EXPECT_GT(summarize(estimate(p, PoseMethod::kPreciseWeighted), p.frames).angle_median_deg,
              1.5 * precise.angle_median_deg) << name;
    p.pose_map = map;
  }
}

TEST(PoseAccuracy, IdealHardwareStaysWithinHalfADegreeAfterTheOrientationCalibration) {
  for (const auto& p : calibrated_gait("none", 30.0, 10.0)) {
    const auto s = summarize(estimate(p, PoseMethod::kPreciseWeighted), p.frames);
    EXPECT_LE(s.angle_median_deg, 0.5) << "A" << p.actuator << "-S" << p.sensor;
    EXPECT_GE(s.posed_share, 0.99);
  }
}

// The pipeline applies a calibration's pose map: the pair keeps the calibration's distance and
// phase source, gets the pose of the rig's absolute phases through the map, and carries its
// quality. Standing still with the default imperfections (A0-S1), against the same pipeline
// without the calibration.
TEST(PoseAccuracy, PipelineAppliesACalibrationsPoseMap) {
  const auto [a, s] = knee_pairs().front();
  const auto wand = run_pose_study("default", sim::Scenario::kWand, 30.0, 1, 1.0, {{a, s}});
  const calibration::PoseMap map = calibration::fit_pose_map(pose_training(wand.front())).map;
  sim::SimulationConfig c = sim_config(sim::Scenario::kStatic, "default");
  c.rig_carrier_phases = true;
  sim::Simulator simulator(c);
  PipelineOptions o = options_for(simulator);
  o.weighted_pose = true;
  FramePipeline plain(simulator.rig(), o);
  const int index = a * static_cast<int>(simulator.rig().sensors.size()) + s;
  PairCalibration cal;
  cal.phase_rad = *rig_phases(simulator.rig(), a, s);
  cal.pose_map = map;
  o.calibration.assign(static_cast<std::size_t>(simulator.rig().pair_count()), std::nullopt);
  o.calibration[static_cast<std::size_t>(index)] = cal;
  FramePipeline mapped(simulator.rig(), o);
  const int n = simulator.rig().frame_size;
  std::vector<float> buffer(static_cast<std::size_t>(n) * simulator.channel_count());
  FrameResult rp = plain.make_result(), rm = mapped.make_result();
  std::vector<sim::NodePose> act, sen;
  std::vector<double> err_plain, err_mapped;
  PoseFrame truth;
  for (int f = 0; f < 400; ++f) {
    simulator.render(buffer.data(), n);
    plain.process_frame(buffer.data(), rp);
    mapped.process_frame(buffer.data(), rm);
    if (f < 70) continue;  // the noise probes' mean settles over 64 frames
    simulator.node_poses(rm.time_s, act, sen);
    truth.true_offset_m = act[a].orientation.transpose() * (sen[s].position_m - act[a].position_m);
    truth.true_rotation = (act[a].orientation.transpose() * sen[s].orientation).transpose();
    const PairResult& pp = rp.pairs[static_cast<std::size_t>(index)];
    const PairResult& pm = rm.pairs[static_cast<std::size_t>(index)];
    ASSERT_EQ(pm.phase_source, PhaseSource::kCalibration);
    ASSERT_TRUE(pm.pose_calibrated && pm.pose_valid && pm.pose_quality.valid);
    ASSERT_FALSE(pp.pose_calibrated);
    if (pp.pose_valid)
      err_plain.push_back(rad_to_deg(pose_error(true, pp.pose.rotation, pp.pose.distance_m * pp.pose.direction, truth).angle_rad));
    err_mapped.push_back(rad_to_deg(pose_error(true, pm.pose.rotation, pm.pose.distance_m * pm.pose.direction, truth).angle_rad));
  }
  EXPECT_LE(quantile(err_mapped, 0.5), 3.0);
  ASSERT_FALSE(err_plain.empty());
  EXPECT_LT(quantile(err_mapped, 0.5), quantile(err_plain, 0.5));
}

}  // namespace
}  // namespace metrack::test
