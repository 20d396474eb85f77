// Synthetic recovery (paper eqs. 9, 10): ideal dipole matrices distorted per coil column
// by known D_k (a few % gain, a few degrees of tilt). Both optimizers start at identity
// and must bring the training cost to ~0 and distances on NEW samples (same D_k) to the
// truth. LM must end no higher than the paper's GD.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "core/calibration/levenberg_marquardt.h"
#include "core/calibration/paper_gd.h"
#include "core/error.h"
#include "tests/core/calibration/synthetic_data.h"

namespace metrack::calibration {
namespace {

using testing::Distortions;
using testing::make_samples;
using testing::random_distortions;

// LM solves an exact (zero-residual) problem to round-off: distances of 0.1-0.6 m carry
// ~1e-16 m of round-off (measured max 3e-16 m); allow four orders of magnitude more.
constexpr double kLmDistanceTolerance_m = 1e-12;
// The paper's GD stops once an iteration improves the cost by less than 1e-15 m^2. On a
// quadratic of Hessian condition number kappa a line-searched gradient step removes at
// least ~c / kappa of the cost c, so the rule can fire as late as c ~ kappa * 1e-15 m^2:
// bound kappa by 1000 (these 3x3 tilts-and-gains are mildly conditioned). Measured: 2e-15
// m^2 for most seeds, but 2.5e-13 m^2 after 47 iterations for seed 1 on an AMD EPYC
// (-march=native changes the rounding and so the iterate where the rule fires). RMSE is
// then below sqrt(1e-12) = 1e-6 m and the worst validation sample a few times that
// (measured 1.5e-6 m): still 3000x below the > 5 mm uncalibrated error they replace.
constexpr double kGdCost_m2 = 1e-12;
constexpr double kGdDistanceTolerance_m = 5e-6;

double max_distance_error_m(const std::vector<TrainingSample>& samples, const PairWeights& w) {
  double worst = 0.0;
  for (const TrainingSample& s : samples)
    worst = std::max(worst, std::abs(calibrated_distance(s.theta, w) - s.true_distance_m));
  return worst;
}

// The cost fixes W_k only up to a rotation Q_k (||Q W theta|| = ||W theta||), so compare
// the invariant W_k^T W_k with D_k^T D_k.
double max_gram_error(const PairWeights& w, const Distortions& d) {
  double worst = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> wk(&w[9 * k]);
    worst = std::max(worst, (wk.transpose() * wk - d[k].transpose() * d[k]).cwiseAbs().maxCoeff());
  }
  return worst;
}

class CalibrationRecovery : public ::testing::TestWithParam<std::uint64_t> {
 protected:
  void SetUp() override {
    sim::Rng rng(GetParam());
    distortions_ = random_distortions(rng, 0.03, 3.0);
    training_ = make_samples(distortions_, 3000, rng);
    validation_ = make_samples(distortions_, 1000, rng);
  }
  Distortions distortions_;
  std::vector<TrainingSample> training_;
  std::vector<TrainingSample> validation_;
};

TEST_P(CalibrationRecovery, BothMethodsRecoverTheDistances) {
  const CalibrationProblem problem(training_);
  const double uncalibrated_error_m = max_distance_error_m(validation_, identity_weights());
  // The distortion must matter, or the test proves nothing.
  ASSERT_GT(uncalibrated_error_m, 5e-3);

  const FitResult gd = paper_gradient_descent(problem);
  const FitResult lm = levenberg_marquardt(problem);

  EXPECT_EQ(gd.stop_reason, StopReason::converged);
  EXPECT_LT(gd.cost_after_m2, kGdCost_m2)
      << "GD " << to_string(gd.stop_reason) << " after " << gd.iterations;
  EXPECT_LT(max_distance_error_m(validation_, gd.weights), kGdDistanceTolerance_m);

  EXPECT_EQ(lm.stop_reason, StopReason::converged);
  EXPECT_LT(lm.iterations, 50);
  EXPECT_LT(lm.cost_after_m2, kLmDistanceTolerance_m * kLmDistanceTolerance_m);
  EXPECT_LT(max_distance_error_m(training_, lm.weights), kLmDistanceTolerance_m);
  EXPECT_LT(max_distance_error_m(validation_, lm.weights), kLmDistanceTolerance_m);
  // The weights themselves, up to the cost's rotation invariance.
  EXPECT_LT(max_gram_error(lm.weights, distortions_), 1e-9);

  EXPECT_LE(lm.cost_after_m2, gd.cost_after_m2);
  EXPECT_NEAR(lm.cost_before_m2, gd.cost_before_m2, 1e-13 * gd.cost_before_m2);
}

INSTANTIATE_TEST_SUITE_P(Seeds, CalibrationRecovery, ::testing::Values(1u, 2u, 3u));

TEST(CalibrationRecoveryNoisy, LmNoWorseThanGdWithNoise) {
  // With noise the minimum is no longer 0, and GD and LM approach the same minimum;
  // LM must get at least as low.
  sim::Rng rng(77);
  const Distortions d = random_distortions(rng, 0.05, 4.0);
  const std::vector<TrainingSample> samples = make_samples(d, 2000, rng, 0.1, 0.6, 0.01);
  const CalibrationProblem problem(samples);
  const FitResult gd = paper_gradient_descent(problem);
  const FitResult lm = levenberg_marquardt(problem);
  EXPECT_LT(gd.cost_after_m2, gd.cost_before_m2);
  EXPECT_LE(lm.cost_after_m2, gd.cost_after_m2);
}

TEST(CalibrationLm, CancelReturnsTheBestWeightsSoFar) {
  sim::Rng rng(5);
  const Distortions d = random_distortions(rng);
  const CalibrationProblem problem(make_samples(d, 500, rng, 0.1, 0.6, 0.01));
  int calls = 0;
  const FitResult run = levenberg_marquardt(problem, {}, [&](int iteration, double) {
    ++calls;
    EXPECT_EQ(iteration, calls);
    return false;
  });
  EXPECT_EQ(run.stop_reason, StopReason::cancelled);
  EXPECT_EQ(run.iterations, 1);
  EXPECT_EQ(calls, 1);
  EXPECT_LT(run.cost_after_m2, run.cost_before_m2);
  EXPECT_NEAR(problem.cost_m2(run.weights), run.cost_after_m2, 1e-13 * run.cost_after_m2);
}

TEST(CalibrationLm, StopsAtMaxIterationsAndRejectsBadStart) {
  sim::Rng rng(6);
  const CalibrationProblem problem(make_samples(random_distortions(rng), 500, rng, 0.1, 0.6, 0.01));
  LevenbergMarquardtOptions o;
  o.max_iterations = 2;
  const FitResult run = levenberg_marquardt(problem, o);
  EXPECT_EQ(run.stop_reason, StopReason::max_iterations);
  EXPECT_EQ(run.iterations, 2);
  ASSERT_EQ(run.costs_m2.size(), 2u);
  EXPECT_LT(run.costs_m2[1], run.costs_m2[0]);
  EXPECT_LT(run.costs_m2[0], run.cost_before_m2);
  o = {};
  o.start[0] = std::nan("");
  EXPECT_THROW(levenberg_marquardt(problem, o), Error);
}

}  // namespace
}  // namespace metrack::calibration
