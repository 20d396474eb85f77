#include "core/pose.h"

#include <cmath>
#include <random>
#include <tuple>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/distance.h"

namespace metrack {
namespace {

Eigen::Matrix3d random_rotation(std::mt19937& g) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(g), n(g), n(g), n(g));
  q.normalize();
  return q.toRotationMatrix();
}

TEST(Pose, IdealDipoleGivesExactDistanceAndPose) {
  std::mt19937 g(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0), r(0.1, 0.6);
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::Vector3d dir(u(g), u(g), u(g));
    if (dir.norm() < 0.1) continue;
    dir.normalize();
    const double dist = r(g);
    const Eigen::Matrix3d r_rel = random_rotation(g);
    const Eigen::Matrix3d theta = dipole_field_matrix(dist * dir, r_rel);
    // Distance from the Frobenius norm alone (paper eq. 7).
    ASSERT_NEAR(distance_from_field(theta), dist, 1e-12 * dist);
    const RelativePose p = pose_from_field(theta);
    ASSERT_NEAR(p.distance_m, dist, 1e-12);
    ASSERT_NEAR(std::abs(p.direction.dot(dir)), 1.0, 1e-10) << trial;
    ASSERT_TRUE(p.rotation_valid);
    ASSERT_LT((p.rotation - r_rel.transpose()).norm(), 1e-9) << trial;
    ASSERT_LT(p.orthogonality_error, 1e-9);
  }
}

TEST(Pose, FrobeniusNormOfPhiIsConstant) {
  std::mt19937 g(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d e = Eigen::Vector3d(u(g), u(g), u(g)).normalized();
    const Eigen::Matrix3d phi = 0.5 * (3.0 * e * e.transpose() - Eigen::Matrix3d::Identity());
    EXPECT_NEAR(phi.squaredNorm(), kPhiNormSquared, 1e-13);
  }
}

TEST(Pose, FlippedSignIsNotAValidRotation) {
  const Eigen::Vector3d offset(0.2, 0.1, -0.15);
  Eigen::Matrix3d theta = dipole_field_matrix(offset, Eigen::Matrix3d::Identity());
  theta.col(1) = -theta.col(1);  // a data-estimated phase flipped one coil
  const RelativePose p = pose_from_field(theta);
  EXPECT_FALSE(p.rotation_valid);
  EXPECT_NEAR(p.distance_m, offset.norm(), 1e-12);  // distance does not care
}

}  // namespace
TEST(Pose, AzimuthElevationRollComposeBackToTheRotation) {
  for (const auto& [a, e, r] : {std::tuple{30.0, -20.0, 75.0}, std::tuple{-170.0, 60.0, -5.0},
                                std::tuple{0.0, 0.0, 0.0}, std::tuple{90.0, 45.0, 180.0}}) {
    const double k = 3.14159265358979323846 / 180.0;
    const Eigen::Matrix3d m = (Eigen::AngleAxisd(a * k, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(e * k, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(r * k, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector3d got = azimuth_elevation_roll_deg(m);
    const Eigen::Matrix3d back = (Eigen::AngleAxisd(got(0) * k, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(got(1) * k, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(got(2) * k, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    EXPECT_LT((back - m).norm(), 1e-12) << a << " " << e << " " << r;
    if (std::abs(e) < 89.0) {
      EXPECT_NEAR(got(1), e, 1e-9);
    }
  }
}

TEST(Pose, HemispherePositionHasANonNegativeComponentAlongTheHemisphere) {
  RelativePose p;
  p.distance_m = 0.3;
  p.direction = Eigen::Vector3d(-0.6, 0.8, 0.0);
  EXPECT_LT((hemisphere_position(p) - Eigen::Vector3d(0.18, -0.24, 0.0)).norm(), 1e-15);
  EXPECT_LT(
      (hemisphere_position(p, Eigen::Vector3d::UnitY()) - Eigen::Vector3d(-0.18, 0.24, 0.0)).norm(),
      1e-15);
}

}  // namespace metrack
