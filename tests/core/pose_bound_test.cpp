// The pose's Cramér–Rao bound (core/pose_bound.h) against closed forms: the Jacobian against
// central differences of the dipole model, the distance's bound with equal noise
// (sigma r^4 / sqrt(13.5), what the field's norm gives), the medians of a Gaussian's norm,
// the smoothing's variance factor against direct sums and white noise through the windows;
// and an efficient estimator (the weighted fit) on a static pose matching the bound.
#include "core/pose_bound.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/estimator/field_smoother.h"
#include "core/estimator/pose_fit.h"
#include "core/pose.h"

namespace metrack {
namespace {

Eigen::Matrix3d rotation_about(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

TEST(PoseBound, JacobianMatchesCentralDifferences) {
  const Eigen::Vector3d p(0.21, -0.08, 0.17);
  const Eigen::Matrix3d r = rotation_about({1, -2, 0.5}, 0.9);
  const PoseJacobian jac = pose_field_jacobian(p, r);
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix3d plus, minus;
    if (k < 3) {
      const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(k);
      plus = dipole_field_matrix(p, (rotation_about(d, d.norm()) * r).transpose());
      minus = dipole_field_matrix(p, (rotation_about(-d, d.norm()) * r).transpose());
    } else {
      const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(k - 3);
      plus = dipole_field_matrix(p + d, r.transpose());
      minus = dipole_field_matrix(p - d, r.transpose());
    }
    const Eigen::Matrix3d numeric = (plus - minus) / (2.0 * h);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(jac(3 * i + j, k), numeric(i, j), 1e-6 * numeric.norm() + 1e-3) << k;
  }
}

TEST(PoseBound, DistanceBoundWithEqualNoiseIsTheNormsClosedForm) {
  // Moving p along e scales the field by (r0/r)^3: dF/dr = -3 F / r, |F|^2 = 1.5 / r^6, and
  // every other parameter's derivative is orthogonal to it, so sd(r) = sigma r^4 / sqrt(13.5).
  std::mt19937 g(3);
  std::normal_distribution<double> n;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d e = Eigen::Vector3d(n(g), n(g), n(g)).normalized();
    const double r = 0.15 + 0.02 * trial;
    const Eigen::Matrix3d rot = rotation_about({n(g), n(g), n(g)}, 2.0 * std::abs(n(g)));
    const double sigma = 3e-3 / std::pow(r, 3);
    const PoseBound b = pose_bound(r * e, rot, Eigen::Matrix3d::Constant(sigma));
    ASSERT_TRUE(b.valid);
    EXPECT_NEAR(b.distance_sd_m, sigma * std::pow(r, 4) / std::sqrt(13.5), 1e-9 * r) << trial;
  }
}

TEST(PoseBound, RotationInformationWithEqualNoiseIsTheClosedForm) {
  // The rotation block of J: sum_ij ([e_k]x R G)_ij ([e_l]x R G)_ij / sigma^2
  // = (tr(M) I - M) / sigma^2 with M = R G^2 R^T = (3 e' e'^T + I) / (4 r^6), e' = R e.
  const Eigen::Vector3d e = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const double r = 0.3, sigma = 0.5;
  const Eigen::Matrix3d rot = rotation_about({0.2, 1, -0.4}, 1.1);
  const PoseMatrix6 info = pose_fisher_information(r * e, rot, Eigen::Matrix3d::Constant(sigma));
  const Eigen::Vector3d ep = rot * e;
  const Eigen::Matrix3d want =
      (5.0 * Eigen::Matrix3d::Identity() - 3.0 * ep * ep.transpose()) / (4.0 * std::pow(r, 6) * sigma * sigma);
  EXPECT_LT((info.topLeftCorner<3, 3>() - want).norm(), 1e-9 * want.norm());
}

TEST(PoseBound, SingularWithoutEnoughInformativeEntries) {
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Constant(-1.0);  // no entry informs
  sigma(0, 0) = 1.0;
  EXPECT_FALSE(pose_bound({0.3, 0, 0}, Eigen::Matrix3d::Identity(), sigma).valid);
}

TEST(PoseBound, MedianOfAGaussiansNorm) {
  // chi with 3 degrees of freedom: median 1.53817 sigma; one dimension: 0.67449 sigma;
  // two equal: Rayleigh, sigma sqrt(2 ln 2).
  EXPECT_NEAR(gaussian_norm_median(4.0 * Eigen::Matrix3d::Identity()), 2.0 * 1.538172, 1e-4);
  EXPECT_NEAR(gaussian_norm_median(Eigen::Vector3d(9.0, 0, 0).asDiagonal()), 3.0 * 0.674490, 1e-3);
  EXPECT_NEAR(gaussian_norm_median(Eigen::Vector3d(0, 1.0, 1.0).asDiagonal()), std::sqrt(2.0 * std::log(2.0)),
              1e-3);
  // Rotated: the same.
  const Eigen::Matrix3d q = rotation_about({1, 1, 0}, 0.7);
  const Eigen::Matrix3d c = q * Eigen::Vector3d(1.0, 0.25, 0.04).asDiagonal() * q.transpose();
  std::mt19937 g(5);
  std::normal_distribution<double> n;
  std::vector<double> norms;
  const Eigen::Matrix3d a = c.llt().matrixL();
  for (int i = 0; i < 200000; ++i) norms.push_back((a * Eigen::Vector3d(n(g), n(g), n(g))).norm());
  std::nth_element(norms.begin(), norms.begin() + 100000, norms.end());
  EXPECT_NEAR(gaussian_norm_median(c), norms[100000], 0.01 * norms[100000]);
}

TEST(PoseBound, SmoothingVarianceFactorOfCorrelatedFrames) {
  EXPECT_DOUBLE_EQ(smoothing_variance_factor({1.0}, 512, 1920), 1.0);
  // Two taps of 1/2: (1 + rho(1)) / 2 with rho(1) = 1 - 512/1920.
  EXPECT_NEAR(smoothing_variance_factor({0.5, 0.5}, 512, 1920), (2.0 - 512.0 / 1920.0) / 2.0, 1e-15);
  // White noise through 1920-sample windows every 512 samples, then the taps: the variance
  // the factor predicts.
  const auto taps = estimator::lowpass_taps(6.0, 93.75, 40, 6.0);
  std::mt19937 g(11);
  std::normal_distribution<double> n;
  const int frames = 20000;
  std::vector<double> x(static_cast<std::size_t>(frames) * 512 + 1920);
  for (double& v : x) v = n(g);
  std::vector<double> prefix(x.size() + 1, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) prefix[i + 1] = prefix[i] + x[i];
  std::vector<double> frame(frames);
  for (int f = 0; f < frames; ++f)
    frame[static_cast<std::size_t>(f)] =
        (prefix[static_cast<std::size_t>(f) * 512 + 1920] - prefix[static_cast<std::size_t>(f) * 512]) / 1920.0;
  double raw = 0.0, smooth = 0.0;
  int count = 0;
  for (int f = 40; f < frames - 40; ++f) {
    double s = 0.0;
    for (int k = -40; k <= 40; ++k) s += taps[static_cast<std::size_t>(k + 40)] * frame[static_cast<std::size_t>(f + k)];
    raw += frame[static_cast<std::size_t>(f)] * frame[static_cast<std::size_t>(f)];
    smooth += s * s;
    ++count;
  }
  const double measured = smooth / raw;
  const double factor = smoothing_variance_factor(taps, 512, 1920);
  EXPECT_NEAR(measured, factor, 0.05 * factor);
  // ~2 B T of the 40 ms window (0.48 at 6 Hz), far from 2 B / frame rate (0.128).
  EXPECT_NEAR(factor, ideal_lowpass_variance_factor(6.0, 0.04), 0.05);
  EXPECT_GT(factor, 0.35);
}

TEST(PoseBound, WeightedFitOnAStaticPoseReachesTheBound) {
  // Unequal noise as on the rig: one element and one carrier ten times noisier.
  const Eigen::Vector3d p(0.24, 0.12, -0.14);
  const Eigen::Matrix3d rot = rotation_about({0.3, -1, 0.6}, 0.8);
  const Eigen::Matrix3d field = dipole_field_matrix(p, rot.transpose());
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Constant(5e-4 * field.norm());
  sigma.row(2) *= 10.0;
  sigma.col(0) *= 3.0;
  const PoseBound b = pose_bound(p, rot, sigma);
  ASSERT_TRUE(b.valid);
  std::mt19937 g(17);
  std::normal_distribution<double> n;
  const int trials = 3000;
  PoseMatrix6 cov = PoseMatrix6::Zero();
  std::vector<double> angles;
  for (int t = 0; t < trials; ++t) {
    Eigen::Matrix3d y = field;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) y(i, j) += sigma(i, j) * n(g);
    const auto fit = estimator::fit_pose(y, sigma);
    ASSERT_TRUE(fit.pose.rotation_valid);
    Eigen::Matrix<double, 6, 1> err;
    const Eigen::AngleAxisd d(fit.pose.rotation * rot.transpose());
    err.head<3>() = d.angle() * d.axis();
    const Eigen::Vector3d q = fit.offset_m.dot(p) < 0.0 ? Eigen::Vector3d(-fit.offset_m) : fit.offset_m;
    err.tail<3>() = q - p;
    cov += err * err.transpose() / trials;
    angles.push_back(d.angle());
  }
  // Sampling error of a variance over 3000 trials: ~2.6 % (one sd); 10 % allows the
  // small bias of a nonlinear fit.
  EXPECT_NEAR(std::sqrt(cov.topLeftCorner<3, 3>().trace()), b.orientation_rms_rad, 0.1 * b.orientation_rms_rad);
  EXPECT_NEAR(std::sqrt(cov.bottomRightCorner<3, 3>().trace()), b.position_rms_m, 0.1 * b.position_rms_m);
  std::nth_element(angles.begin(), angles.begin() + trials / 2, angles.end());
  EXPECT_NEAR(angles[trials / 2], b.orientation_median_rad, 0.1 * b.orientation_median_rad);
  // The closed form (core/pose.h) is not efficient with unequal noise: its angle's spread
  // exceeds the bound.
  double closed = 0.0;
  for (int t = 0; t < trials; ++t) {
    Eigen::Matrix3d y = field;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) y(i, j) += sigma(i, j) * n(g);
    const RelativePose c = pose_from_field(y);
    closed += std::pow(Eigen::AngleAxisd(c.rotation * rot.transpose()).angle(), 2) / trials;
  }
  EXPECT_GT(std::sqrt(closed), 1.3 * b.orientation_rms_rad);
}

// The live view's quality (pose_quality): at the fitted pose its bound is the CRB's root mean
// square, its estimate follows the residual: on average the bound where the field is the
// dipole's plus noise (reduced chi-square 1), well above it where one element's gain is 5 % off.
TEST(PoseBound, QualityOfAFittedPoseIsTheBoundScaledByTheResidual) {
  const Eigen::Vector3d p(0.24, 0.12, -0.14);
  const Eigen::Matrix3d rot = rotation_about({0.3, -1, 0.6}, 0.8);
  const Eigen::Matrix3d field = dipole_field_matrix(p, rot.transpose());
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Constant(5e-4 * field.norm());
  sigma.row(2) *= 10.0;
  const PoseBound b = pose_bound(p, rot, sigma);
  std::mt19937 g(23);
  std::normal_distribution<double> n;
  const int trials = 2000;
  double chi2 = 0.0, bound_rad = 0.0, estimate2 = 0.0, bound_m = 0.0, chi2_biased = 0.0;
  for (int t = 0; t < trials; ++t) {
    Eigen::Matrix3d y = field;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) y(i, j) += sigma(i, j) * n(g);
    const auto fit = estimator::fit_pose(y, sigma);
    const PoseQuality q = pose_quality(y, sigma, fit.offset_m, fit.pose.rotation);
    ASSERT_TRUE(q.valid);
    chi2 += q.reduced_chi2 / trials;
    bound_rad += q.bound_angle_rad / trials;
    bound_m += q.bound_position_m / trials;
    estimate2 += q.estimate_angle_rad * q.estimate_angle_rad / trials;
    Eigen::Matrix3d off = y;
    off.row(0) *= 1.05;
    const auto fit_off = estimator::fit_pose(off, sigma);
    chi2_biased += pose_quality(off, sigma, fit_off.offset_m, fit_off.pose.rotation).reduced_chi2 / trials;
  }
  // Three degrees of freedom: the mean reduced chi-square is 1 (sd of the mean 0.018).
  EXPECT_NEAR(chi2, 1.0, 0.08);
  EXPECT_NEAR(bound_rad, b.orientation_rms_rad, 0.02 * b.orientation_rms_rad);
  EXPECT_NEAR(bound_m, b.position_rms_m, 0.02 * b.position_rms_m);
  EXPECT_NEAR(std::sqrt(estimate2), b.orientation_rms_rad, 0.1 * b.orientation_rms_rad);
  // The gain error adds what the pose cannot absorb: for a small error, the weighted bias's
  // part outside the Jacobian's column space, ||(I - P_J) b||^2 (linearized, noiseless).
  PoseJacobian jw = pose_field_jacobian(p, rot);
  Eigen::Matrix<double, 9, 1> bias;
  Eigen::Matrix3d small = field;
  small.row(0) *= 1.001;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      jw.row(3 * i + j) /= sigma(i, j);
      bias(3 * i + j) = (small(i, j) - field(i, j)) / sigma(i, j);
    }
  const Eigen::Matrix<double, 9, 1> unexplained =
      bias - jw * (jw.transpose() * jw).ldlt().solve(jw.transpose() * bias);
  const auto fit_small = estimator::fit_pose(small, sigma);
  const PoseQuality q_small = pose_quality(small, sigma, fit_small.offset_m, fit_small.pose.rotation);
  EXPECT_NEAR(3.0 * q_small.reduced_chi2, unexplained.squaredNorm(), 0.03 * unexplained.squaredNorm());
  // With noise, noise and model error add: the mean reduced chi-square is 1 plus that of the
  // noiseless biased field at its fit, and the estimate is that much above the bound.
  Eigen::Matrix3d off = field;
  off.row(0) *= 1.05;
  const auto fit_off = estimator::fit_pose(off, sigma);
  const double model = pose_quality(off, sigma, fit_off.offset_m, fit_off.pose.rotation).reduced_chi2;
  EXPECT_GT(model, 1.0);  // the case tests something
  EXPECT_NEAR(chi2_biased, 1.0 + model, 0.1 * (1.0 + model));
  // No noise estimate, no quality.
  EXPECT_FALSE(pose_quality(field, Eigen::Matrix3d::Zero(), p, rot).valid);
}

}  // namespace
}  // namespace metrack
