// Knee angles by the joint coordinate system (core/gait/knee_angles.h): known
// rotations give known angles (closed forms), the static trial's mean
// rotation, and the simulator's knee model through its mounted nodes.
#include "core/gait/knee_angles.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/error.h"
#include "core/sim/motion.h"
#include "core/units.h"

namespace metrack::gait {
namespace {

Eigen::Matrix3d about(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg_to_rad(deg), axis.normalized()).toRotationMatrix();
}

TEST(KneeAngles, PureFlexionIsAboutTheMedioLateralAxisOnBothLegs) {
  // The shank turned about the thigh's y (left) axis by +30 deg: its distal
  // end (-z) moves backwards (-x), which is knee flexion.
  const Eigen::Matrix3d k = about(Eigen::Vector3d::UnitY(), 30.0);
  const Eigen::Vector3d foot = k * Eigen::Vector3d(0, 0, -1);
  EXPECT_LT(foot.x(), 0.0);
  for (const Leg leg : kLegs) {
    const KneeAnglesDeg a = jcs_knee_angles(k, leg);
    EXPECT_NEAR(a.flexion, 30.0, 1e-12);
    EXPECT_NEAR(a.adduction, 0.0, 1e-12);
    EXPECT_NEAR(a.internal_rotation, 0.0, 1e-12);
  }
  EXPECT_NEAR(jcs_knee_angles(about(Eigen::Vector3d::UnitY(), -5.0), Leg::kLeft).flexion, -5.0,
              1e-12);
}

TEST(KneeAngles, AdductionMovesTheFootMediallyOnEachLeg) {
  // About the anterior (x) axis: the foot moves to +y (the subject's left),
  // medial for the right leg (adduction, varus), lateral for the left leg.
  const Eigen::Matrix3d k = about(Eigen::Vector3d::UnitX(), 8.0);
  EXPECT_GT((k * Eigen::Vector3d(0, 0, -1)).y(), 0.0);
  EXPECT_NEAR(jcs_knee_angles(k, Leg::kRight).adduction, 8.0, 1e-12);
  EXPECT_NEAR(jcs_knee_angles(k, Leg::kLeft).adduction, -8.0, 1e-12);
  EXPECT_NEAR(jcs_knee_angles(k, Leg::kRight).flexion, 0.0, 1e-12);
}

TEST(KneeAngles, InternalRotationTurnsTheShankMedially) {
  // About the long (z) axis: the shank's anterior axis turns to +y, medial for
  // the right leg (internal rotation), lateral for the left.
  const Eigen::Matrix3d k = about(Eigen::Vector3d::UnitZ(), 12.0);
  EXPECT_GT((k * Eigen::Vector3d::UnitX()).y(), 0.0);
  EXPECT_NEAR(jcs_knee_angles(k, Leg::kRight).internal_rotation, 12.0, 1e-12);
  EXPECT_NEAR(jcs_knee_angles(k, Leg::kLeft).internal_rotation, -12.0, 1e-12);
}

TEST(KneeAngles, CombinedRotationFollowsTheJointCoordinateSystem) {
  // Grood & Suntay: flexion about the thigh-fixed axis e1, then ab/adduction
  // about the floating axis e2 = e3 x e1, then axial rotation about the
  // shank-fixed e3. Built from those axes explicitly (not from the Cardan
  // product the code uses) and decomposed back.
  const double flex = 62.0, add = 7.0, rot = -15.0;
  for (const Leg leg : kLegs) {
    const double s = leg == Leg::kRight ? 1.0 : -1.0;
    const Eigen::Vector3d e1 = Eigen::Vector3d::UnitY();
    const Eigen::Matrix3d after_flex = about(e1, flex);
    const Eigen::Vector3d e2 = after_flex * Eigen::Vector3d::UnitX();  // floating axis
    const Eigen::Matrix3d after_add = about(e2, s * add) * after_flex;
    const Eigen::Vector3d e3 = after_add.col(2);  // the shank's long axis
    const Eigen::Matrix3d k = about(e3, s * rot) * after_add;
    EXPECT_NEAR(e2.dot(e1), 0.0, 1e-12);
    EXPECT_NEAR(e2.dot(k.col(2)), 0.0, 1e-12);  // e2 is perpendicular to e1 and e3
    const KneeAnglesDeg a = jcs_knee_angles(k, leg);
    EXPECT_NEAR(a.flexion, flex, 1e-9);
    EXPECT_NEAR(a.adduction, add, 1e-9);
    EXPECT_NEAR(a.internal_rotation, rot, 1e-9);
    const Eigen::Matrix3d back = knee_rotation_of(a, leg);
    EXPECT_LT((back - k).norm(), 1e-12);
  }
}

TEST(KneeAngles, FlexionBeyondNinetyDegreesStaysUnambiguous) {
  const KneeAnglesDeg a =
      jcs_knee_angles(knee_rotation_of({125.0, -4.0, 9.0}, Leg::kLeft), Leg::kLeft);
  EXPECT_NEAR(a.flexion, 125.0, 1e-9);
  EXPECT_NEAR(a.adduction, -4.0, 1e-9);
  EXPECT_NEAR(a.internal_rotation, 9.0, 1e-9);
}

TEST(KneeAngles, MeanRotationIsTheKarcherMean) {
  // Rotations symmetric about a centre c (c exp(+-w)): their geodesic mean is c.
  const Eigen::Matrix3d c = about(Eigen::Vector3d(1, 2, 3), 40.0);
  std::vector<Eigen::Matrix3d> rs;
  for (const Eigen::Vector3d& w :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(0.3, -1, 0.2)}) {
    rs.push_back(c * about(w, 9.0));
    rs.push_back(c * about(w, -9.0));
  }
  EXPECT_LT(rotation_angle_deg(mean_rotation(rs), c), 1e-6);
  EXPECT_NEAR(rotation_angle_deg(c, c * about(Eigen::Vector3d::UnitZ(), 33.0)), 33.0, 1e-9);
  EXPECT_THROW(mean_rotation({}), Error);
}

TEST(KneeAngles, StoredRotationIsReadAsTheShankInTheThigh) {
  // Stored: the sensor's axes in actuator coordinates, R_act^T R_sen.
  const Eigen::Matrix3d thigh = about(Eigen::Vector3d(0.2, 1, 0.1), 25.0);
  const Eigen::Matrix3d shank = thigh * about(Eigen::Vector3d::UnitY(), 40.0);
  const auto row_major = [](const Eigen::Matrix3d& m) {
    std::vector<double> v(9);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) v[static_cast<std::size_t>(3 * r + c)] = m(r, c);
    return v;
  };
  const Eigen::Matrix3d want = thigh.transpose() * shank;
  // Actuator on the shank, sensor on the thigh (the simulated rig).
  EXPECT_LT((shank_in_thigh(row_major(shank.transpose() * thigh).data(), false) - want).norm(),
            1e-12);
  EXPECT_LT((shank_in_thigh(row_major(thigh.transpose() * shank).data(), true) - want).norm(),
            1e-12);
}

// The simulator's knee model through its mounted nodes (every node carries a
// random mounting rotation of a few degrees): the standing trial's mean
// orientation as neutral, a walk's per-frame flexion against the model's.
TEST(KneeAngles, SimulatedNodesGiveTheKneeModelsFlexion) {
  sim::MotionConfig stand;
  stand.scenario = sim::Scenario::kStand;
  stand.seed = 7;
  sim::MotionConfig walk = stand;
  walk.scenario = sim::Scenario::kGait;
  const sim::MotionModel still(stand), moving(walk);
  std::vector<sim::NodePose> act, sen;
  const auto stored = [&](const sim::MotionModel& m, double t, int leg) {
    m.poses(t, act, sen);
    // Right: A0 on the shank, S1 on the thigh; left: A1, S0.
    const Eigen::Matrix3d ra = act[leg == 0 ? 0 : 1].orientation;
    const Eigen::Matrix3d rs = sen[leg == 0 ? 1 : 0].orientation;
    const Eigen::Matrix3d m3 = ra.transpose() * rs;
    std::vector<double> v(9);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) v[static_cast<std::size_t>(3 * r + c)] = m3(r, c);
    return v;
  };
  for (const Leg leg : kLegs) {
    const int sim_leg = leg == Leg::kRight ? 0 : 1;
    std::vector<double> still_rot, walk_rot, truth_deg;
    for (int f = 0; f < 20; ++f) {
      const std::vector<double> v = stored(still, 0.1 * f, sim_leg);
      still_rot.insert(still_rot.end(), v.begin(), v.end());
    }
    for (int f = 0; f < 300; ++f) {
      const double t = 0.01 * f;
      const std::vector<double> v = stored(moving, t, sim_leg);
      walk_rot.insert(walk_rot.end(), v.begin(), v.end());
      truth_deg.push_back(rad_to_deg(moving.knee_flexion_rad(t, sim_leg)));
    }
    LegKneeAngles k;
    k.leg = leg;
    neutral_from_static(k, still_rot, false);
    EXPECT_EQ(k.neutral_frames, 20);
    EXPECT_LT(k.neutral_spread_deg, 1e-9);  // standing still
    // With the thigh node's true mounting (motion.cpp: its orientation is the
    // thigh's times mount[2 + sensor], so the anatomical axes in node
    // coordinates are mount^T) the chain is exact.
    const Eigen::Matrix3d mount = moving.subject().mount[2 + (sim_leg == 0 ? 1 : 0)];
    knee_angles_per_frame(k, walk_rot, false, mount.transpose());
    double max_flex = 0.0, exact_err = 0.0;
    for (std::size_t f = 0; f < truth_deg.size(); ++f) {
      max_flex = std::max(max_flex, truth_deg[f]);
      exact_err = std::max(exact_err, std::abs(k.flexion_deg[f] - truth_deg[f]));
      EXPECT_NEAR(k.adduction_deg[f], 0.0, 1e-9);  // the model's knee only flexes
      EXPECT_NEAR(k.internal_rotation_deg[f], 0.0, 1e-9);
    }
    EXPECT_GT(max_flex, 40.0);
    EXPECT_LT(exact_err, 1e-9) << to_string(leg);
    // With the nominal axes (docs/dev/knee-angles.md#node-axes) the mounting
    // tilt (6 deg per axis, motion.cpp) turns the flexion axis: the error
    // grows with flexion, about theta (1 - cos tilt), and stays within the
    // acceptance's 3 deg.
    knee_angles_per_frame(k, walk_rot, false);
    double nominal_err = 0.0;
    for (std::size_t f = 0; f < truth_deg.size(); ++f)
      nominal_err = std::max(nominal_err, std::abs(k.flexion_deg[f] - truth_deg[f]));
    std::printf("%s: mounting tilt %.1f deg, flexion error with nominal axes <= %.2f deg\n",
                to_string(leg), rotation_angle_deg(mount, Eigen::Matrix3d::Identity()),
                nominal_err);
    EXPECT_LT(nominal_err, 3.0) << to_string(leg);
  }
}

TEST(KneeAngles, StrideSummaryOfAKnownCurve) {
  // 60 + 20 sin(2 pi t / T) over strides of T = 1 s: range 40 deg, curve the
  // sine at 101 points, SD 0 (every stride the same).
  std::vector<double> t, y;
  for (int i = 0; i <= 4000; ++i) {
    t.push_back(0.001 * i);
    y.push_back(60.0 + 20.0 * std::sin(kTwoPi * t.back()));
  }
  y[2500] = std::nan("");  // a gap in the third stride
  const std::vector<Stride> strides = {{0.0, 1.0}, {1.0, 2.0}, {2.0, 3.0}, {3.0, 4.0}};
  const AngleStrides a = summarize_angle(t, y, strides);
  EXPECT_EQ(a.strides_with_gaps, 1);
  EXPECT_EQ(a.range.count, 3);
  EXPECT_NEAR(a.range.mean, 40.0, 1e-3);
  EXPECT_TRUE(std::isnan(a.range_deg[2]));
  ASSERT_EQ(a.curve_mean_deg.size(), static_cast<std::size_t>(kCurvePoints));
  for (int k = 0; k < kCurvePoints; ++k) {
    EXPECT_NEAR(a.curve_mean_deg[k], 60.0 + 20.0 * std::sin(kTwoPi * k / 100.0), 1e-3);
    EXPECT_NEAR(a.curve_sd_deg[k], 0.0, 1e-6);
  }
}

}  // namespace
}  // namespace metrack::gait
