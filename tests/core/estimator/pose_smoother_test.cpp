// The pose series smoother (core/estimator/pose_smoother.h): a constant pose and a constant
// rotation rate pass unchanged (symmetric taps reproduce a geodesic), white noise on the
// rotation shrinks by the taps' sum of squares, n/a frames stay n/a, an outlier does not
// drag its neighbours, and offsets of either sign are averaged on one side.
#include "core/estimator/pose_smoother.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/estimator/field_smoother.h"

namespace metrack::estimator {
namespace {

Eigen::Matrix3d rot(const Eigen::Vector3d& v) {
  const double a = v.norm();
  return a == 0.0 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(a, v / a).toRotationMatrix();
}

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(PoseSmoother, AGeodesicPassesUnchanged) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -1).normalized();
  const Eigen::Matrix3d base = rot({0.3, -0.2, 0.5});
  std::vector<PoseSample> in(300);
  for (int k = 0; k < 300; ++k)
    in[static_cast<std::size_t>(k)] = {true, rot(0.004 * k * axis) * base, Eigen::Vector3d(0.3, 0.001 * k, 0.1)};
  const auto out = smooth_poses(in);
  // Away from the ends (where the window is one-sided and renormalized) a constant rate is kept.
  for (int k = 40; k < 260; ++k) {
    EXPECT_LT(angle_between(out[static_cast<std::size_t>(k)].rotation, in[static_cast<std::size_t>(k)].rotation), 1e-9) << k;
    EXPECT_LT((out[static_cast<std::size_t>(k)].offset_m - in[static_cast<std::size_t>(k)].offset_m).norm(), 1e-12);
  }
}

TEST(PoseSmoother, WhiteRotationNoiseShrinksByTheTapsSumOfSquares) {
  std::mt19937 g(9);
  std::normal_distribution<double> n(0.0, 0.02);
  const Eigen::Matrix3d truth = rot({0.1, 0.7, -0.3});
  std::vector<PoseSample> in(4000);
  for (auto& s : in) s = {true, rot({n(g), n(g), n(g)}) * truth, Eigen::Vector3d(0.3 + n(g), n(g), n(g))};
  const PoseSmootherOptions o;
  const auto taps = lowpass_taps(o.cutoff_hz, o.frame_rate_hz, o.half_taps, o.kaiser_beta);
  double sum2 = 0.0;
  for (double t : taps) sum2 += t * t;
  const auto out = smooth_poses(in, o);
  double before = 0.0, after = 0.0;
  for (std::size_t k = 40; k + 40 < in.size(); ++k) {
    before += std::pow(angle_between(in[k].rotation, truth), 2);
    after += std::pow(angle_between(out[k].rotation, truth), 2);
  }
  EXPECT_NEAR(after / before, sum2, 0.1 * sum2);
}

TEST(PoseSmoother, GapsOutliersAndSignsOfTheOffset) {
  std::vector<PoseSample> in(200);
  const Eigen::Matrix3d truth = rot({0.2, 0.1, 0.4});
  for (int k = 0; k < 200; ++k)
    in[static_cast<std::size_t>(k)] = {true, truth, (k % 2 ? -1.0 : 1.0) * Eigen::Vector3d(0.2, -0.1, 0.3)};
  in[100].valid = false;
  in[60].rotation = rot({1.5, 0, 0}) * truth;  // posed wrongly by 86 degrees
  const auto out = smooth_poses(in);
  EXPECT_FALSE(out[100].valid);
  for (std::size_t k = 0; k < in.size(); ++k) {
    if (k == 100 || k == 60) continue;
    EXPECT_LT(angle_between(out[k].rotation, truth), 1e-12) << k;
    EXPECT_LT((out[k].offset_m - in[k].offset_m).norm(), 1e-12) << k;  // on its own side
  }
}

}  // namespace
}  // namespace metrack::estimator
