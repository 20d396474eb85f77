// CalibrationProblem and LineCost against independent references: the cost written out
// with core/distance.h (std::pow, no fast root), central finite differences for the
// gradient and the Jacobian, and the input policy of calibration_model.h.
#include "core/calibration/calibration_model.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "core/distance.h"
#include "core/error.h"
#include "tests/core/calibration/synthetic_data.h"

namespace metrack::calibration {
namespace {

using testing::make_samples;
using testing::random_distortions;
using testing::random_weights;

// Independent of the SoA loops and of the Newton sixth root (paper eq. 14 verbatim).
double reference_cost_m2(const std::vector<TrainingSample>& samples, const PairWeights& w) {
  double sum = 0.0;
  for (const TrainingSample& s : samples) {
    const double e = s.true_distance_m - calibrated_distance(s.theta, w);
    sum += e * e;
  }
  return sum / static_cast<double>(samples.size());
}

// Central differences: truncation ~h^2 c''' and round-off ~eps c / h; with c ~ 1e-4 m^2,
// entries of the gradient ~1e-4..1e-2 and h = 1e-5 both are below 1e-9 relative.
constexpr double kFdStep = 1e-5;
// The brief's requirement for analytic vs numeric derivatives.
constexpr double kFdRelative = 1e-6;
// The fast sixth root is exact to a few ulp; summing 1e3 squared residuals adds ~1e-14.
constexpr double kCostRelative = 1e-12;

PairWeights finite_difference_gradient(const std::vector<TrainingSample>& samples,
                                       const PairWeights& w) {
  PairWeights g{};
  for (int j = 0; j < kWeightCount; ++j) {
    PairWeights plus = w;
    PairWeights minus = w;
    plus[j] += kFdStep;
    minus[j] -= kFdStep;
    g[j] = (reference_cost_m2(samples, plus) - reference_cost_m2(samples, minus)) / (2 * kFdStep);
  }
  return g;
}

double max_abs(const PairWeights& g) {
  double m = 0.0;
  for (double x : g) m = std::max(m, std::abs(x));
  return m;
}

class CalibrationModel : public ::testing::Test {
 protected:
  void SetUp() override {
    sim::Rng rng(20250101);
    samples_ = make_samples(random_distortions(rng), 400, rng, 0.1, 0.6, 0.02);
  }
  std::vector<TrainingSample> samples_;
};

TEST_F(CalibrationModel, CostMatchesReferenceFormula) {
  const CalibrationProblem problem(samples_);
  ASSERT_EQ(problem.sample_count(), samples_.size());
  sim::Rng rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const PairWeights w = trial == 0 ? identity_weights() : random_weights(rng, 0.1);
    const double expected = reference_cost_m2(samples_, w);
    EXPECT_NEAR(problem.cost_m2(w), expected, kCostRelative * expected) << trial;
    PairWeights g{};
    EXPECT_NEAR(problem.cost_and_gradient(w, g), expected, kCostRelative * expected) << trial;
  }
}

TEST_F(CalibrationModel, AnalyticGradientMatchesFiniteDifferences) {
  const CalibrationProblem problem(samples_);
  sim::Rng rng(11);
  for (int trial = 0; trial < 6; ++trial) {
    const PairWeights w = trial == 0 ? identity_weights() : random_weights(rng, 0.05 * trial);
    PairWeights g{};
    problem.cost_and_gradient(w, g);
    const PairWeights fd = finite_difference_gradient(samples_, w);
    const double scale = max_abs(fd);
    ASSERT_GT(scale, 0.0);
    for (int j = 0; j < kWeightCount; ++j)
      EXPECT_NEAR(g[j], fd[j], kFdRelative * scale) << "trial " << trial << " weight " << j;
  }
}

TEST_F(CalibrationModel, JacobianAndNormalEquationsAgreeWithFiniteDifferences) {
  const std::vector<TrainingSample> few(samples_.begin(), samples_.begin() + 60);
  const CalibrationProblem problem(few);
  sim::Rng rng(13);
  const PairWeights w = random_weights(rng, 0.1);
  Eigen::VectorXd rho;
  Jacobian jac;
  problem.residuals_and_jacobian(w, rho, jac);
  ASSERT_EQ(rho.size(), 60);
  ASSERT_EQ(jac.rows(), 60);
  const double jac_scale = jac.cwiseAbs().maxCoeff();
  for (std::size_t n = 0; n < few.size(); ++n) {
    const auto row = static_cast<Eigen::Index>(n);
    const double r_hat = calibrated_distance(few[n].theta, w);
    EXPECT_NEAR(rho(row), r_hat - few[n].true_distance_m, 1e-14);
    for (int j = 0; j < kWeightCount; ++j) {
      PairWeights plus = w;
      PairWeights minus = w;
      plus[j] += kFdStep;
      minus[j] -= kFdStep;
      const double fd =
          (calibrated_distance(few[n].theta, plus) - calibrated_distance(few[n].theta, minus)) /
          (2 * kFdStep);
      EXPECT_NEAR(jac(row, j), fd, kFdRelative * jac_scale) << n << " " << j;
    }
  }
  NormalMatrix jtj;
  WeightVector jtr;
  const double cost = problem.normal_equations(w, jtj, jtr);
  const double n = static_cast<double>(few.size());
  EXPECT_NEAR(cost, rho.squaredNorm() / n, kCostRelative * cost);
  const NormalMatrix expected_jtj = jac.transpose() * jac / n;
  WeightVector expected_jtr;
  for (int j = 0; j < kWeightCount; ++j) expected_jtr(j) = jac.col(j).dot(rho) / n;
  EXPECT_LT((jtj - expected_jtj).norm(), 1e-12 * expected_jtj.norm());
  EXPECT_LT((jtr - expected_jtr).norm(), 1e-12 * expected_jtr.norm());
  // dc/dw = 2 J^T rho / N ties the two derivative paths together.
  PairWeights g{};
  problem.cost_and_gradient(w, g);
  EXPECT_LT((to_vector(g) - 2.0 * jtr).norm(), 1e-12 * jtr.norm());
}

TEST_F(CalibrationModel, LineCostMatchesFullCostAlongTheRay) {
  const CalibrationProblem problem(samples_);
  sim::Rng rng(17);
  const PairWeights w = random_weights(rng, 0.05);
  PairWeights g{};
  problem.cost_and_gradient(w, g);
  LineCost line;
  line.prepare(problem, w, g);
  for (const double alpha : {0.0, 1e-6, 1e-2, 1.0, 7.5, 100.0, 1000.0}) {
    PairWeights moved = w;
    for (int j = 0; j < kWeightCount; ++j) moved[j] -= alpha * g[j];
    const double full = problem.cost_m2(moved);
    EXPECT_NEAR(line.cost_m2(alpha), full, kCostRelative * full) << alpha;
    // Early exit: a bound below the cost gives +inf, a bound above gives the cost.
    EXPECT_EQ(line.cost_m2(alpha, 0.5 * full), std::numeric_limits<double>::infinity());
    EXPECT_NEAR(line.cost_m2(alpha, 2.0 * full), full, kCostRelative * full);
  }
}

// LineCost::compare settles a trial only when cost_m2 would decide it the same way: for
// random weights and directions, over step sizes from the polynomial path to far beyond
// the bound's range, and bounds on both sides of the cost at every distance from it
// (down to round-off, where the verdict must be "unknown").
void expect_compare_never_contradicts_cost(const CalibrationProblem& problem, sim::Rng& rng,
                                           int* settled, int* tried) {
  for (int draw = 0; draw < 6; ++draw) {
    const PairWeights w = random_weights(rng, 0.05);
    PairWeights g{};
    problem.cost_and_gradient(w, g);
    PairWeights d = g;  // the descent's direction, and random ones
    if (draw % 2 == 1)
      for (double& x : d) x = 1e-3 * rng.normal();
    LineCost line;
    line.prepare(problem, w, d);
    for (double alpha = 1000.0; alpha > 1e-12; alpha *= 0.8) {
      const double c = line.cost_m2(alpha);
      for (const double rel :
           {-0.5, -1e-2, -1e-4, -1e-6, -1e-9, -1e-13, 0.0, 1e-13, 1e-9, 1e-6, 1e-4, 1e-2, 0.5}) {
        const double bound = c * (1.0 + rel);
        const LineCost::Verdict v = line.compare(alpha, bound);
        ++*tried;
        if (v == LineCost::Verdict::unknown) continue;
        ++*settled;
        const bool below = line.cost_m2(alpha, bound) <= bound;
        ASSERT_EQ(v == LineCost::Verdict::below, below)
            << "alpha " << alpha << " rel " << rel << " cost " << c;
        // And against the direct formula of eq. 14 (std::pow, no LineCost).
        PairWeights moved = w;
        for (int j = 0; j < kWeightCount; ++j) moved[j] -= alpha * d[j];
        if (std::abs(rel) >= 1e-9) {
          EXPECT_EQ(v == LineCost::Verdict::below, problem.cost_m2(moved) <= bound) << alpha;
        }
      }
      // Within round-off of the cost the bound must not pretend to know.
      EXPECT_EQ(line.compare(alpha, c), LineCost::Verdict::unknown) << alpha;
    }
  }
}

TEST_F(CalibrationModel, LineCostCompareNeverContradictsTheCost) {
  const CalibrationProblem problem(samples_);
  sim::Rng rng(23);
  int settled = 0;
  int tried = 0;
  expect_compare_never_contradicts_cost(problem, rng, &settled, &tried);
  // It must also be useful: most bounds that are not within 1e-9 of the cost are settled.
  EXPECT_GT(settled, tried / 3) << settled << " of " << tried;
}

// Ideal dipole samples at 0.1 um to 1 km (beyond the fast root's range at both ends,
// where prepare() and the cost passes take std::pow), `per_distance` at each.
std::vector<TrainingSample> extreme_distance_samples(sim::Rng& rng, int per_distance) {
  std::vector<TrainingSample> samples;
  for (const double r : {1e-7, 1e-6, 1e-3, 0.01, 0.3, 10.0, 1e3}) {
    for (int i = 0; i < per_distance; ++i) {
      TrainingSample s;
      s.theta =
          dipole_field_matrix(r * testing::random_unit_vector(rng), testing::random_rotation(rng));
      s.true_distance_m = r * (1.0 + 0.01 * rng.normal());
      samples.push_back(s);
    }
  }
  return samples;
}

TEST(CalibrationModelRange, LineCostCompareOnSamplesOfTheSlowRootPath) {
  // Distances from 0.1 um to 1 km: s beyond the fast root's range takes std::pow in
  // prepare(); the bound is built from the same r^(0) and must stay consistent.
  sim::Rng rng(29);
  const std::vector<TrainingSample> samples = extreme_distance_samples(rng, 6);
  const CalibrationProblem problem(samples);
  int settled = 0;
  int tried = 0;
  expect_compare_never_contradicts_cost(problem, rng, &settled, &tried);
  EXPECT_GT(settled, 0);
}

TEST(CalibrationModelRange, LineCostCompareIsUnknownForNonFiniteBoundsAndLargeSteps) {
  sim::Rng rng(31);
  const std::vector<TrainingSample> samples = make_samples(random_distortions(rng), 100, rng);
  const CalibrationProblem problem(samples);
  const PairWeights w = identity_weights();
  PairWeights g{};
  problem.cost_and_gradient(w, g);
  LineCost line;
  line.prepare(problem, w, g);
  const double c = line.cost_m2(1.0);
  EXPECT_EQ(line.compare(1.0, std::numeric_limits<double>::infinity()), LineCost::Verdict::unknown);
  EXPECT_EQ(line.compare(1.0, std::numeric_limits<double>::quiet_NaN()),
            LineCost::Verdict::unknown);
  // A step so large that |h| may exceed 1/2: the series bound does not hold there.
  EXPECT_EQ(line.compare(1e12, c), LineCost::Verdict::unknown);
}

TEST(CalibrationModelRange, SixthRootExactOverExtremeDistances) {
  // 1 mm to 1 km, and beyond the fast root's range (s > 1e36 at r = 1e-6 m) where the
  // slow std::pow path must take over.
  sim::Rng rng(19);
  const std::vector<TrainingSample> samples = extreme_distance_samples(rng, 5);
  const CalibrationProblem problem(samples);
  const PairWeights w = random_weights(rng, 0.02);
  const double expected = reference_cost_m2(samples, w);
  EXPECT_NEAR(problem.cost_m2(w), expected, kCostRelative * expected);
}

TEST_F(CalibrationModel, SkipsInvalidSamplesAndExcludesFarOnes) {
  std::vector<TrainingSample> samples(samples_.begin(), samples_.begin() + 40);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  samples[0].theta(1, 2) = nan;       // missing field entry
  samples[1].true_distance_m = nan;   // no optical reference
  samples[2].theta.setZero();         // no signal
  samples[3].true_distance_m = -0.2;  // impossible reference
  samples[4].theta(0, 0) = std::numeric_limits<double>::infinity();
  samples[5].true_distance_m = 0.7;  // beyond 0.6 m
  samples[6].true_distance_m = 0.65;
  const CalibrationProblem problem(samples, 0.6);
  EXPECT_EQ(problem.skipped_count(), 5u);
  EXPECT_EQ(problem.excluded_count(), 2u);
  EXPECT_EQ(problem.sample_count(), 33u);
  // The cost is that of the kept samples only.
  const std::vector<TrainingSample> kept(samples.begin() + 7, samples.end());
  const double expected = reference_cost_m2(kept, identity_weights());
  EXPECT_NEAR(problem.cost_m2(identity_weights()), expected, kCostRelative * expected);
}

TEST_F(CalibrationModel, FewerSamplesThanWeightsIsAnErrorNamingTheCounts) {
  std::vector<TrainingSample> samples(samples_.begin(), samples_.begin() + 30);
  for (int i = 0; i < 4; ++i) samples[i].true_distance_m = std::nan("");
  try {
    const CalibrationProblem problem(samples);
    FAIL() << "expected metrack::Error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("at least 27"), std::string::npos) << message;
    EXPECT_NE(message.find("got 26 of 30"), std::string::npos) << message;
    EXPECT_NE(message.find("4 skipped"), std::string::npos) << message;
  }
  // Exactly 27 valid samples are enough.
  samples[0].true_distance_m = 0.3;
  EXPECT_NO_THROW(CalibrationProblem{samples});
  EXPECT_THROW(CalibrationProblem(std::vector<TrainingSample>{}), Error);
}

TEST(CalibrationModelWeights, VectorRoundTripKeepsThePaperOrder) {
  PairWeights w{};
  for (int j = 0; j < kWeightCount; ++j) w[j] = j;
  const WeightVector v = to_vector(w);
  for (int j = 0; j < kWeightCount; ++j) EXPECT_EQ(v(j), j);
  EXPECT_EQ(to_weights(v), w);
}

}  // namespace
}  // namespace metrack::calibration
