// The noise-weighted pose fit (core/estimator/pose_fit.h): exact on ideal dipoles from any
// pose, the hemisphere rule, a sign error refused, the in-phase projection against its
// closed form, and the noise shape of the entries against the sensor model.
#include "core/estimator/pose_fit.h"

#include <cmath>
#include <complex>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/dsp/sensor_model.h"
#include "core/pipeline.h"
#include "core/sim/hardware.h"

namespace metrack::estimator {
namespace {

Eigen::Matrix3d random_rotation(std::mt19937& g) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(g), n(g), n(g), n(g)).normalized().toRotationMatrix();
}

TEST(PoseFit, ExactOnIdealDipolesWithAnyWeights) {
  std::mt19937 g(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0), r(0.1, 0.6), w(0.1, 10.0);
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::Vector3d dir(u(g), u(g), u(g));
    if (dir.norm() < 0.1) continue;
    dir.normalize();
    const double dist = r(g);
    const Eigen::Matrix3d r_rel = random_rotation(g);
    Eigen::Matrix3d sigma;
    for (int k = 0; k < 9; ++k) sigma(k / 3, k % 3) = w(g);
    const auto fit = fit_pose(dipole_field_matrix(dist * dir, r_rel), sigma);
    ASSERT_TRUE(fit.pose.rotation_valid) << trial;
    EXPECT_NEAR(fit.pose.distance_m, dist, 1e-10) << trial;
    EXPECT_NEAR(std::abs(fit.pose.direction.dot(dir)), 1.0, 1e-10) << trial;
    EXPECT_LT((fit.pose.rotation - r_rel.transpose()).norm(), 1e-9) << trial;
    EXPECT_LT(fit.relative_residual, 1e-9);
    // The canonical sign of RelativePose (largest |component| positive).
    Eigen::Index k = 0;
    fit.pose.direction.cwiseAbs().maxCoeff(&k);
    EXPECT_GT(fit.pose.direction(k), 0.0);
  }
}

TEST(PoseFit, KeepsTheHemisphereRule) {
  // The field is even in p: -p gives the same fit, and hemisphere_position puts both at x >= 0.
  const Eigen::Vector3d p(-0.2, 0.15, 0.1);
  const auto fit = fit_pose(dipole_field_matrix(p, Eigen::Matrix3d::Identity()), Eigen::Matrix3d::Ones());
  const Eigen::Vector3d placed = hemisphere_position(fit.pose);
  EXPECT_LT((placed + p).norm(), 1e-10);  // -p has x > 0
  EXPECT_GE(placed.x(), 0.0);
}

TEST(PoseFit, AFlippedSignIsNotPosed) {
  const Eigen::Vector3d offset(0.2, 0.1, -0.15);
  for (int col = 0; col < 3; ++col) {
    Eigen::Matrix3d theta = dipole_field_matrix(offset, Eigen::Matrix3d::Identity());
    theta.col(col) = -theta.col(col);  // a data-estimated phase flipped one coil
    EXPECT_FALSE(fit_pose(theta, Eigen::Matrix3d::Ones()).pose.rotation_valid) << col;
  }
  Eigen::Matrix3d theta = dipole_field_matrix(offset, Eigen::Matrix3d::Identity());
  theta(0, 0) = -theta(0, 0);  // the largest entry flipped
  EXPECT_FALSE(fit_pose(theta, Eigen::Matrix3d::Ones()).pose.rotation_valid);
}

TEST(PoseFit, ProjectionIsTheInPhasePart) {
  PairRatios z;
  Eigen::Matrix3d phi, scale;
  for (int k = 0; k < 9; ++k) {
    phi(k / 3, k % 3) = 0.3 * k - 1.0;
    scale(k / 3, k % 3) = 1.0 + k;
    z[static_cast<std::size_t>(k)] = std::polar(0.5 + k, phi(k / 3, k % 3) + (k % 2 ? 0.2 : 3.1415926535897932 - 0.1));
  }
  const Eigen::Matrix3d y = projected_field(z, scale, phase_rotation(phi));
  for (int k = 0; k < 9; ++k) {
    const double want = (0.5 + k) * (k % 2 ? std::cos(0.2) : -std::cos(0.1)) * (1.0 + k);
    EXPECT_NEAR(y(k / 3, k % 3), want, 1e-12) << k;
  }
}

TEST(PoseFit, NoiseShapeFollowsTheSensorModel) {
  const Rig rig = sim::default_rig();
  const std::vector<double> probes = {7375.0, 7725.0};
  const Eigen::Matrix3d scale = pair_scale(rig, 1, 2);
  // All thermal: flat after the equalizer, half the power in phase.
  const Eigen::Matrix3d flat = entry_noise_shape(rig, 1, 2, probes, 1.0);
  EXPECT_LT((flat - 0.5 * scale.cwiseProduct(scale)).norm(), 1e-12 * flat.norm());
  // All electronic: 1/|H_s|^2 at the carrier over its mean at the probes.
  const Eigen::Matrix3d el = entry_noise_shape(rig, 1, 2, probes, 0.0);
  for (int i = 0; i < 3; ++i) {
    const auto s = dsp::SensorResponse::of(rig.sensors[2].elements[i], rig.sample_rate_hz);
    const auto inv2 = [&](double f) { return std::pow(dsp::sensor_model_magnitude(s, f), -2); };
    const double probe = 0.5 * (inv2(7375.0) + inv2(7725.0));
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(el(i, j), 0.5 * scale(i, j) * scale(i, j) * inv2(rig.actuators[1].coils[j].frequency_hz) / probe,
                  1e-12 * el(i, j));
  }
}

}  // namespace
}  // namespace metrack::estimator
