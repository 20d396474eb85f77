// core/pair_distance.h against an ideal dipole's closed form.
#include "core/pair_distance.h"

#include <cmath>
#include <complex>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/pose.h"

namespace metrack {
namespace {

// The ratios an ideal dipole at `offset` gives, with element phases phi and
// a scale of 2 everywhere: z_ij = theta_ij / scale_ij * exp(j phi_ij).
PairRatios dipole_ratios(const Eigen::Vector3d& offset, const Eigen::Matrix3d& phase_rad,
                         const Eigen::Matrix3d& scale) {
  const Eigen::Matrix3d r_rel =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d theta = dipole_field_matrix(offset, r_rel);
  PairRatios z{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      at(z, i, j) = theta(i, j) / scale(i, j) * std::polar(1.0, phase_rad(i, j));
  return z;
}

TEST(PairDistance, AnIdealDipoleGivesItsDistanceWithAndWithoutACalibration) {
  const Eigen::Matrix3d scale = Eigen::Matrix3d::Constant(2.0);
  Eigen::Matrix3d phase;
  phase << 0.1, -0.2, 0.3, 1.0, 0.5, -0.7, 0.05, 0.9, -1.2;
  const Eigen::Vector3d offset = 0.3 * Eigen::Vector3d(0.6, -0.48, 0.64);  // |offset| = 0.3 m
  const PairRatios z = dipole_ratios(offset, phase, scale);
  const PairRatios rotation = phase_rotation(phase);
  EXPECT_NEAR(pair_distance(z, scale, rotation, nullptr), 0.3, 1e-12);
  const PairWeights identity = identity_weights();
  EXPECT_NEAR(pair_distance(z, scale, rotation, &identity), 0.3, 1e-12);
  // Weights scaling every coil's field by 2: r ∝ (sum |W theta|^2)^(-1/6).
  PairWeights twice = identity;
  for (double& w : twice) w *= 2.0;
  EXPECT_NEAR(pair_distance(z, scale, rotation, &twice), 0.3 / std::pow(4.0, 1.0 / 6.0), 1e-12);
  // Without a calibration the rotation is not used.
  EXPECT_EQ(pair_distance(z, scale, PairRatios{}, nullptr),
            pair_distance(z, scale, rotation, nullptr));
}

}  // namespace
}  // namespace metrack
