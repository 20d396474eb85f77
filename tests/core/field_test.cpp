#include "core/field.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/distance.h"
#include "core/phase_estimator.h"
#include "core/units.h"

namespace metrack {
namespace {

TEST(Field, SignFromPhaseAndMagnitudeNeverLost) {
  PairRatios z{};
  Eigen::Matrix3d scale = Eigen::Matrix3d::Constant(2.0);
  Eigen::Matrix3d phi = Eigen::Matrix3d::Constant(deg_to_rad(-90.0));
  // Entry (0,0): positive coupling at phi = -90 deg; entry (1,2): negative.
  at(z, 0, 0) = std::polar(3.0, deg_to_rad(-90.0));
  at(z, 1, 2) = std::polar(5.0, deg_to_rad(90.0));
  const SignedField f = signed_field(z, scale, phi);
  EXPECT_DOUBLE_EQ(f.theta(0, 0), 6.0);
  EXPECT_DOUBLE_EQ(f.theta(1, 2), -10.0);
  EXPECT_NEAR(f.phase_residual_rms_rad, 0.0, 1e-12);
  // A wrong phi (off by 80 degrees) keeps every magnitude.
  const SignedField wrong = signed_field(z, scale, phi.array() + deg_to_rad(80.0));
  EXPECT_DOUBLE_EQ(std::abs(wrong.theta(0, 0)), 6.0);
  EXPECT_DOUBLE_EQ(std::abs(wrong.theta(1, 2)), 10.0);
  EXPECT_NEAR(std::abs(wrong.phase_residual_rad(0, 0)), deg_to_rad(80.0), 1e-12);
  EXPECT_NEAR(wrong.theta.norm(), field_norm_unsigned(z, scale), 1e-12);
}

TEST(Field, WrapHelpers) {
  EXPECT_NEAR(wrap_half_pi(deg_to_rad(100.0)), deg_to_rad(-80.0), 1e-12);
  EXPECT_NEAR(wrap_half_pi(deg_to_rad(-100.0)), deg_to_rad(80.0), 1e-12);
  EXPECT_NEAR(wrap_half_pi(kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_pi(deg_to_rad(190.0)), deg_to_rad(-170.0), 1e-12);
}

TEST(PhaseEstimator, PrincipalAxisOfNoisySamplesNearPrior) {
  PhaseEstimator est;
  const double phi = deg_to_rad(-93.0);
  std::srand(3);
  for (int n = 0; n < 2000; ++n) {
    PairRatios z{};
    for (int k = 0; k < 9; ++k) {
      const double a = std::sin(0.01 * n + k) * (k + 1);  // signed, changes sign
      const std::complex<double> noise(0.01 * (std::rand() / double(RAND_MAX) - 0.5),
                                       0.01 * (std::rand() / double(RAND_MAX) - 0.5));
      z[k] = a * std::polar(1.0, phi) + noise;
    }
    est.add(z);
  }
  const Eigen::Matrix3d prior = Eigen::Matrix3d::Constant(deg_to_rad(-80.0));
  const Eigen::Matrix3d got = est.estimate(prior);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(got(k / 3, k % 3), phi, deg_to_rad(0.2));
  // With a prior near +87 deg the same axis is reported as phi + pi.
  const Eigen::Matrix3d other = est.estimate(Eigen::Matrix3d::Constant(deg_to_rad(87.0)));
  EXPECT_NEAR(other(0, 0), phi + kPi, deg_to_rad(0.2));
}

TEST(Distance, CalibratedWithIdentityEqualsUncalibrated) {
  Eigen::Matrix3d theta;
  theta << 1, 2, 3, -4, 5, 6, 7, -8, 9;
  EXPECT_NEAR(calibrated_distance(theta, identity_weights()), distance_from_field(theta), 1e-15);
  EXPECT_TRUE(std::isnan(distance_from_field(Eigen::Matrix3d::Zero())));
  // Scaling every weight by 8 halves the distance (r ~ norm^(-1/3)).
  PairWeights w = identity_weights();
  for (double& v : w) v *= 8.0;
  EXPECT_NEAR(calibrated_distance(theta, w), distance_from_field(theta) / 2.0, 1e-14);
}

TEST(Distance, ApplyWeightsUsesPaperOrder) {
  // weights[9k + 3r + c] = row r, column c of W_k.
  PairWeights w{};
  w[9 * 1 + 3 * 0 + 2] = 1.0;  // W_y: row 0 takes theta_y's element 2
  Eigen::Matrix3d theta = Eigen::Matrix3d::Zero();
  theta(2, 1) = 5.0;
  const Eigen::Matrix3d out = apply_weights(theta, w);
  EXPECT_DOUBLE_EQ(out(0, 1), 5.0);
  EXPECT_DOUBLE_EQ(out.norm(), 5.0);
}

}  // namespace
}  // namespace metrack
