// The orientation calibration (core/calibration/pose_calibration.h) against a known map: fields
// made as A F B from random poses (F the ideal dipole field, A and B the hardware's mixing of
// rows and columns) give back left = A^-1 and right = B^-1, and the pose of a mapped field is
// the reference's; with noise the recovered poses sit at the noise; bad training sets are
// refused by count.
#include "core/calibration/pose_calibration.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/error.h"
#include "core/pose.h"

namespace metrack::calibration {
namespace {

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// Tilted axes (a few degrees) and gains a few percent off: what the simulator's imperfections draw.
Eigen::Matrix3d hardware_mix(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 0.04);
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) += n(rng);
  return m;
}

struct Training {
  std::vector<PoseTrainingSample> samples;
  Eigen::Matrix3d a, b;
};

Training make_training(int count, double noise_share, unsigned seed) {
  std::mt19937 rng(seed);
  Training t;
  t.a = hardware_mix(rng);
  t.b = hardware_mix(rng);
  std::uniform_real_distribution<double> r(0.15, 0.5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < count; ++k) {
    PoseTrainingSample s;
    s.true_offset_m = r(rng) * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    s.true_rotation = random_rotation(rng);
    const Eigen::Matrix3d f = dipole_field_matrix(s.true_offset_m, s.true_rotation.transpose());
    // Equal noise on every entry, a share of the field's rms at 0.3 m.
    const double sigma = noise_share * dipole_field_matrix({0.3, 0, 0}, Eigen::Matrix3d::Identity()).norm() / 3.0;
    s.sigma = Eigen::Matrix3d::Constant(sigma);
    s.field = t.a * f * t.b;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s.field(i, j) += sigma * n(rng);
    t.samples.push_back(s);
  }
  return t;
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / 3.141592653589793;
}

TEST(PoseCalibration, RecoversAKnownMapFromNoiselessPoses) {
  const Training t = make_training(200, 0.0, 1);
  PoseMapOptions o;
  o.prior_sd = 0.0;  // nothing but the data
  const PoseMapFit fit = fit_pose_map(t.samples, o);
  EXPECT_EQ(fit.samples, 200u);
  // The product is what is determined (a scale may move between the sides).
  const Eigen::Matrix3d a_inv = t.a.inverse(), b_inv = t.b.inverse();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l)
          EXPECT_NEAR(fit.map.left(i, j) * fit.map.right(k, l), a_inv(i, j) * b_inv(k, l), 1e-9);
  EXPECT_GT(fit.relative_rms_before, 0.02);
  EXPECT_LT(fit.relative_rms_after, 1e-9);
  // The mapped field's pose is the reference's, where the raw field's is off by degrees.
  double worst_raw = 0.0;
  for (const auto& s : t.samples) {
    const RelativePose raw = pose_from_field(s.field);
    const RelativePose mapped = pose_from_field(apply(fit.map, s.field));
    ASSERT_TRUE(mapped.rotation_valid);
    EXPECT_LT(angle_deg(mapped.rotation, s.true_rotation), 1e-6);
    EXPECT_NEAR(mapped.distance_m, s.true_offset_m.norm(), 1e-9);
    worst_raw = std::max(worst_raw, angle_deg(raw.rotation, s.true_rotation));
  }
  EXPECT_GT(worst_raw, 3.0);
}

TEST(PoseCalibration, WithNoiseTheMappedPosesSitAtTheNoiseAndThePriorCostsNothing) {
  // 1 % noise: the raw poses' errors come from the map, the mapped ones' from the noise.
  const Training train = make_training(400, 0.01, 2);
  Training test = make_training(400, 0.0, 3);
  for (auto& s : test.samples)  // the same hardware as the training set, other poses
    s.field = train.a * dipole_field_matrix(s.true_offset_m, s.true_rotation.transpose()) * train.b;
  for (double prior : {0.0, 0.05}) {
    PoseMapOptions o;
    o.prior_sd = prior;
    const PoseMapFit fit = fit_pose_map(train.samples, o);
    EXPECT_NEAR(fit.chi2_per_entry_after, 1.0, 0.1) << prior;  // the noise, as given
    std::vector<double> mapped, raw;
    for (const auto& s : test.samples) {
      mapped.push_back(angle_deg(pose_from_field(apply(fit.map, s.field)).rotation, s.true_rotation));
      raw.push_back(angle_deg(pose_from_field(s.field).rotation, s.true_rotation));
    }
    std::nth_element(mapped.begin(), mapped.begin() + 200, mapped.end());
    std::nth_element(raw.begin(), raw.begin() + 200, raw.end());
    EXPECT_LT(mapped[200], 0.1) << prior;  // 3600 equations for 17 numbers at 1 % noise
    EXPECT_GT(raw[200], 1.0) << prior;
  }
}

TEST(PoseCalibration, MapNoiseKeepsTheIdentityAndMixesVariances) {
  Eigen::Matrix3d sigma;
  sigma << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  EXPECT_TRUE(map_noise(PoseMap{}, sigma).isApprox(sigma, 1e-15));
  PoseMap swap;
  swap.left << 0, 1, 0, 1, 0, 0, 0, 0, 1;  // rows 0 and 1 exchanged
  swap.right = 2.0 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d m = map_noise(swap, sigma);
  EXPECT_DOUBLE_EQ(m(0, 0), 2.0 * sigma(1, 0));
  EXPECT_DOUBLE_EQ(m(1, 2), 2.0 * sigma(0, 2));
  PoseMap mix;
  mix.left(0, 1) = 1.0;  // row 0 + row 1: variances add
  EXPECT_DOUBLE_EQ(map_noise(mix, sigma)(0, 0), std::hypot(sigma(0, 0), sigma(1, 0)));
}

TEST(PoseCalibration, RefusesTooFewSamplesAndPosesThatDoNotDetermineTheMap) {
  Training t = make_training(8, 0.0, 4);
  t.samples.push_back({});  // no reference: skipped, counted
  try {
    fit_pose_map(t.samples);
    FAIL() << "8 samples accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("8 usable samples"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1 skipped"), std::string::npos) << e.what();
  }
  // One pose repeated: without a prior nothing fixes the map's other directions.
  Training one = make_training(1, 0.0, 5);
  std::vector<PoseTrainingSample> same(50, one.samples.front());
  PoseMapOptions o;
  o.prior_sd = 0.0;
  EXPECT_THROW(fit_pose_map(same, o), Error);
  // With the prior it stays near the identity instead of failing.
  const PoseMapFit fit = fit_pose_map(same);
  EXPECT_LT((fit.map.left * fit.map.right - Eigen::Matrix3d::Identity()).norm(), 1.0);
}

}  // namespace
}  // namespace metrack::calibration
