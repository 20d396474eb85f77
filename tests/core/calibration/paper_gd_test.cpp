// The paper's gradient descent (eqs. 15-17, DESIGN 4) checked step by step against an
// independent line search written here with CalibrationProblem::cost_m2 only.
#include "core/calibration/paper_gd.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/calibration/calibration_model.h"
#include "core/error.h"
#include "tests/core/calibration/synthetic_data.h"

namespace metrack::calibration {
namespace {

using testing::make_samples;
using testing::random_distortions;

constexpr double kAlpha0 = 1000.0;
constexpr double kRho = 0.8;
constexpr double kSigma = 1e-4;
// The optimizer's own cost passes and CalibrationProblem::cost_m2 sum the same terms in
// different vector orders: equal to ~10 ulp, not bit for bit.
constexpr double kSameCost = 1e-13;

// Weights after exactly k iterations: the descent is deterministic, so a run capped at k
// iterations passes through the same iterates as a longer run.
PairWeights iterate(const CalibrationProblem& p, int k) {
  PaperGdOptions o;
  o.max_iterations = k;
  o.min_improvement_m2 = 0.0;  // never stop early here
  return paper_gradient_descent(p, o).weights;
}

PairWeights step(const PairWeights& w, double alpha, const PairWeights& g) {
  PairWeights out = w;
  for (int j = 0; j < kWeightCount; ++j) out[j] -= alpha * g[j];
  return out;
}

class CalibrationPaperGd : public ::testing::Test {
 protected:
  void SetUp() override {
    sim::Rng rng(4242);
    samples_ = make_samples(random_distortions(rng), 300, rng, 0.1, 0.6, 0.01);
  }
  std::vector<TrainingSample> samples_;
};

TEST_F(CalibrationPaperGd, EveryStepIsTheFirstArmijoStepFromAlpha0) {
  const CalibrationProblem problem(samples_);
  constexpr int kIterations = 25;
  PaperGdOptions o;
  o.max_iterations = kIterations;
  o.min_improvement_m2 = 0.0;
  const FitResult run = paper_gradient_descent(problem, o);
  ASSERT_EQ(run.iterations, kIterations);
  ASSERT_EQ(run.step_sizes.size(), static_cast<std::size_t>(kIterations));

  bool some_step_grew = false;  // shows the data exercise the restart at alpha0
  for (int k = 0; k < kIterations; ++k) {
    const PairWeights w = iterate(problem, k);
    PairWeights g{};
    const double c = problem.cost_and_gradient(w, g);
    double gtg = 0.0;
    for (double x : g) gtg += x * x;
    // Independent backtracking from alpha0, eq. 16/17.
    double expected_alpha = kAlpha0;
    while (problem.cost_m2(step(w, expected_alpha, g)) > c - kSigma * expected_alpha * gtg)
      expected_alpha *= kRho;
    EXPECT_DOUBLE_EQ(run.step_sizes[k], expected_alpha) << "iteration " << k;
    // ... and the search itself tried alpha0, rho alpha0, ..., alpha: m + 1 trials.
    const long m = std::lround(std::log(expected_alpha / kAlpha0) / std::log(kRho));
    EXPECT_EQ(run.trials.at(k), m + 1) << "iteration " << k;
    const PairWeights next = iterate(problem, k + 1);
    for (int j = 0; j < kWeightCount; ++j)
      ASSERT_NEAR(next[j], w[j] - run.step_sizes[k] * g[j], 1e-15) << k << " " << j;
    // Armijo holds on the accepted step, with the full cost.
    const double c_next = problem.cost_m2(next);
    EXPECT_LE(c_next, c - kSigma * run.step_sizes[k] * gtg) << "iteration " << k;
    EXPECT_NEAR(run.costs_m2[k], c_next, kSameCost * c_next);
    if (k > 0 && run.step_sizes[k] > run.step_sizes[k - 1]) some_step_grew = true;
  }
  EXPECT_TRUE(some_step_grew) << "no iteration took a larger step than its predecessor: a "
                                 "search that did not restart at alpha0 would pass unnoticed";
}

TEST(CalibrationPaperGdHandChecked, OneDimensionalProblemFollowsTheScalarRecursion) {
  // 27 identical samples, theta = I/2, truth R = 1.05 * uncalibrated distance. By symmetry
  // the descent from identity moves the three weights (W_k)_kk together, w, and the cost is
  //   c(w) = (r^(w) - R)^2,  r^(w) = (3/2 / s)^(1/6),  s = 3 w^2 / 4,
  // and each of the three diagonal weights has dc/dd = -(r^ - R) r^ / (4.5 w), so
  // g^T g = 3 (dc/dd)^2. The paper's recursion, written out in scalars here, must give the
  // same step sizes (alpha restarting at 1000 every iteration), weights and stop.
  std::vector<TrainingSample> samples(27);
  for (TrainingSample& s : samples) s.theta = 0.5 * Eigen::Matrix3d::Identity();
  const double truth = 1.05 * distance_from_field(samples[0].theta);
  for (TrainingSample& s : samples) s.true_distance_m = truth;
  const CalibrationProblem problem(samples);
  const FitResult run = paper_gradient_descent(problem);

  const auto r_hat = [](double w) { return std::pow(1.5 / (0.75 * w * w), 1.0 / 6.0); };
  const auto cost = [&](double w) { return (r_hat(w) - truth) * (r_hat(w) - truth); };
  double w = 1.0;
  std::vector<double> alphas;
  std::vector<double> ws;
  for (int k = 0; k < 2000; ++k) {
    const double c = cost(w);
    const double g = -(r_hat(w) - truth) * r_hat(w) / (4.5 * w);
    const double gtg = 3.0 * g * g;
    double alpha = kAlpha0;
    while (cost(w - alpha * g) > c - kSigma * alpha * gtg) alpha *= kRho;
    w -= alpha * g;
    alphas.push_back(alpha);
    ws.push_back(w);
    if (c - cost(w) < 1e-15) break;
  }
  ASSERT_GT(alphas.size(), 1u);
  ASSERT_EQ(run.step_sizes.size(), alphas.size());
  EXPECT_EQ(run.stop_reason, StopReason::converged);
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    EXPECT_DOUBLE_EQ(run.step_sizes[k], alphas[k]) << "iteration " << k;
    const long m = std::lround(std::log(alphas[k] / kAlpha0) / std::log(kRho));
    EXPECT_EQ(run.trials.at(k), m + 1) << "iteration " << k;  // restarted at alpha0
  }
  // Only entry (k, k) of W_k sees the field (theta_k = e_k / 2): j = 9k + 4k. The other
  // weights have zero gradient and keep their identity values.
  for (int j = 0; j < kWeightCount; ++j) {
    const double expected = j % 13 == 0 ? ws.back() : identity_weights()[j];
    EXPECT_NEAR(run.weights[j], expected, 1e-14) << j;
  }
  // And the minimum is the hand-derived one: r^(w) = 1.05 r^(1) gives w = 1.05^-3.
  // (r^ depends on w^2: the first step, alpha = 1000 * 0.8^m, may jump to the mirror image.)
  EXPECT_NEAR(std::abs(ws.back()), std::pow(1.05, -3.0), 1e-6);
}

TEST(CalibrationPaperGdBudget, StopsAfter2000Iterations) {
  // Gait-like geometry (narrow range of directions and orientations) makes the cost ill
  // conditioned: improvements stay far above 1e-15 m^2 for all 2000 iterations.
  sim::Rng rng(4242);
  const CalibrationProblem problem(
      testing::make_gait_like_samples(random_distortions(rng, 0.05, 4.0), 300, rng, 5.0, 0.01));
  const FitResult run = paper_gradient_descent(problem);
  EXPECT_EQ(run.stop_reason, StopReason::max_iterations) << "cost " << run.cost_after_m2;
  EXPECT_EQ(run.iterations, 2000);
  EXPECT_EQ(run.step_sizes.size(), 2000u);
  EXPECT_EQ(run.costs_m2.size(), 2000u);
  // Monotone decrease, each improvement at least the tolerance.
  double previous = run.cost_before_m2;
  for (const double c : run.costs_m2) {
    EXPECT_LT(c, previous);
    EXPECT_GE(previous - c, 1e-15);
    previous = c;
  }
  EXPECT_EQ(run.cost_after_m2, run.costs_m2.back());
  EXPECT_NEAR(problem.cost_m2(run.weights), run.cost_after_m2, kSameCost * run.cost_after_m2);
}

// The descent's line search asks LineCost::compare before a pass over the data; that
// must change no decision. Reference: the same recursion with a LineCost::cost_m2 pass
// for every trial (the search before the bound existed), written out here.
TEST(CalibrationPaperGdBound, TheBoundChangesNoDecisionOfTheDescent) {
  sim::Rng rng(777);
  const CalibrationProblem problem(
      testing::make_gait_like_samples(random_distortions(rng, 0.05, 4.0), 500, rng, 5.0, 0.01));
  PaperGdOptions o;
  o.max_iterations = 600;
  const FitResult run = paper_gradient_descent(problem, o);

  LineCost line;
  PairWeights w = o.start;
  PairWeights g{};
  double cost = line.prepare_descent(problem, w, g);
  std::vector<double> alphas;
  std::vector<int> trials;
  for (int k = 0; k < o.max_iterations; ++k) {
    double gtg = 0.0;
    for (const double x : g) gtg += x * x;
    double alpha = kAlpha0;
    int m = 0;
    PairWeights w_next{};
    PairWeights g_next{};
    double cost_next = cost;
    for (;; alpha *= kRho) {
      const double bound = cost - kSigma * alpha * gtg;
      ++m;
      if (!(line.cost_m2(alpha, bound) <= bound)) continue;
      w_next = step(w, alpha, g);
      cost_next = line.prepare_descent(problem, w_next, g_next);
      if (cost_next <= bound) break;
      line.prepare(problem, w, g);
    }
    alphas.push_back(alpha);
    trials.push_back(m);
    const double improvement = cost - cost_next;
    w = w_next;
    g = g_next;
    cost = cost_next;
    if (improvement < o.min_improvement_m2) break;
  }
  ASSERT_EQ(run.step_sizes, alphas);
  EXPECT_EQ(run.trials, trials);
  EXPECT_EQ(run.weights, w);  // bit for bit: the same passes in the same order
  EXPECT_EQ(run.cost_after_m2, cost);
  // And the bound did the work: far fewer passes than trials.
  long long trial_count = 0;
  for (const int t : run.trials) trial_count += t;
  EXPECT_LT(run.cost_evaluations, trial_count / 2)
      << run.cost_evaluations << " passes for " << trial_count << " trials";
}

TEST_F(CalibrationPaperGd, ConvergesWhenTheImprovementFallsBelowTheTolerance) {
  const CalibrationProblem problem(samples_);
  PaperGdOptions o;
  o.min_improvement_m2 = 1e-10;  // reached long before 2000 iterations on these data
  const FitResult run = paper_gradient_descent(problem, o);
  EXPECT_EQ(run.stop_reason, StopReason::converged);
  ASSERT_GE(run.iterations, 2);
  ASSERT_LT(run.iterations, 2000);
  const auto& c = run.costs_m2;
  const std::size_t last = c.size() - 1;
  EXPECT_LT(c[last - 1] - c[last], o.min_improvement_m2);
  double previous = run.cost_before_m2;
  for (std::size_t k = 0; k < last; ++k) {
    EXPECT_GE(previous - c[k], o.min_improvement_m2) << k;
    previous = c[k];
  }
}

TEST_F(CalibrationPaperGd, LineSearchFailureEndsTheDescentWithTheStartWeights) {
  const CalibrationProblem problem(samples_);
  PaperGdOptions probe;
  probe.max_iterations = 1;
  const double first_alpha = paper_gradient_descent(problem, probe).step_sizes.at(0);
  PaperGdOptions o;
  o.min_step = first_alpha * 1.01;  // the one Armijo step of iteration 1 is now too small
  const FitResult run = paper_gradient_descent(problem, o);
  EXPECT_EQ(run.stop_reason, StopReason::line_search_failed);
  EXPECT_EQ(run.iterations, 0);
  EXPECT_EQ(run.weights, identity_weights());
  EXPECT_EQ(run.cost_after_m2, run.cost_before_m2);
}

TEST_F(CalibrationPaperGd, CancelReturnsTheBestWeightsSoFar) {
  const CalibrationProblem problem(samples_);
  std::vector<double> reported;
  const FitResult run = paper_gradient_descent(problem, {}, [&](int iteration, double cost) {
    reported.push_back(cost);
    EXPECT_EQ(iteration, static_cast<int>(reported.size()));
    return iteration < 5;
  });
  EXPECT_EQ(run.stop_reason, StopReason::cancelled);
  EXPECT_EQ(run.iterations, 5);
  ASSERT_EQ(reported.size(), 5u);
  EXPECT_LE(run.cost_after_m2, run.cost_before_m2);
  EXPECT_EQ(run.cost_after_m2, reported.back());
  EXPECT_NEAR(problem.cost_m2(run.weights), run.cost_after_m2, kSameCost * run.cost_after_m2);
  EXPECT_EQ(run.weights, iterate(problem, 5));
}

TEST_F(CalibrationPaperGd, StartAtTheExactWeightsStaysThere) {
  sim::Rng rng(99);
  const testing::Distortions d = random_distortions(rng);
  const std::vector<TrainingSample> exact = make_samples(d, 200, rng);
  const CalibrationProblem problem(exact);
  PaperGdOptions o;
  o.start = testing::exact_weights(d);
  const FitResult run = paper_gradient_descent(problem, o);
  EXPECT_LT(run.cost_before_m2, 1e-28);  // round-off of 0.1..0.6 m distances
  EXPECT_LE(run.cost_after_m2, run.cost_before_m2);
  EXPECT_LE(run.iterations, 1);
  EXPECT_NE(run.stop_reason, StopReason::max_iterations);
}

TEST_F(CalibrationPaperGd, RejectsUnusableOptions) {
  const CalibrationProblem problem(samples_);
  PaperGdOptions o;
  o.start[4] = std::nan("");
  EXPECT_THROW(paper_gradient_descent(problem, o), Error);
  o = {};
  o.step_shrink = 1.0;
  EXPECT_THROW(paper_gradient_descent(problem, o), Error);
  o = {};
  o.start.fill(0.0);  // s = 0: infinite distances, infinite cost
  EXPECT_THROW(paper_gradient_descent(problem, o), Error);
}

}  // namespace
}  // namespace metrack::calibration
