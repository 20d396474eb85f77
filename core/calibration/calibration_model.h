#pragma once
// Spatial calibration cost of one actuator-sensor pair (paper section 2.3, eqs. 9-14;
// docs/dev/architecture.md#calibration). For sample n with distorted field matrix theta~ (columns
// theta~_k, one per coil k) and optical reference distance r_n:
//   u_k  = W_k theta~_k                                  (eq. 10)
//   s    = sum_k ||u_k||^2
//   r^   = (3/2)^(1/6) s^(-1/6)                          (eqs. 11, 12)
//   c(w) = (1/N) sum_n (r_n - r^_n)^2   [m^2]            (eq. 14)
// and analytically, with e = r^ - r and w_j = (W_k)_{rc} = weights[9k + 3r + c]:
//   dr^/dw_j = -(r^ / (3 s)) u_k[r] theta~_{ck}
//   dc/dw_j  = (2/N) sum_n e_n dr^_n/dw_j.
// The cost is invariant under W_k -> Q_k W_k for any orthogonal Q_k (nine flat
// directions), so its Hessian is singular; both optimizers cope with that.
//
// Input policy (decided here, relied on by the optimizers): a sample whose theta has a
// non-finite entry or zero norm, or whose true distance is not finite and positive, is
// SKIPPED and counted in skipped_count() (frames without signal or without optical
// reference are ordinary in recordings, so they must not abort a calibration). Samples
// farther than max_distance_m are left out and counted in excluded_count() (training
// uses the frames within range). Fewer than 27 remaining samples (one per
// weight) is an error: the problem is then underdetermined.
//
// Speed (the paper's GD runs up to 2000 iterations of ~10 line-search trials over every
// sample): samples are stored structure-of-arrays and processed in fixed-size blocks on
// the stack, so no evaluation allocates. s is computed as a quadratic form in theta~
// (see the .cpp), and the sixth root by a vectorizable first guess plus two series
// corrections, exact to round-off (std::pow does not vectorize). LineCost reduces each
// line-search trial to a short polynomial per sample. The cost passes sum the same terms
// in different vector orders, so c(w) from different methods agrees to ~1e-15 relative,
// not bit for bit.
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/distance.h"

namespace metrack::calibration {

inline constexpr int kWeightCount = 27;  // 3 coils x 3x3 (eq. 13)

struct TrainingSample {
  Eigen::Matrix3d theta = Eigen::Matrix3d::Zero();  // signed field matrix theta~, 1/m^3
  double true_distance_m = 0.0;                     // optical reference
};

using WeightVector = Eigen::Matrix<double, kWeightCount, 1>;
using NormalMatrix = Eigen::Matrix<double, kWeightCount, kWeightCount>;
using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, kWeightCount>;

WeightVector to_vector(const PairWeights& w);
PairWeights to_weights(const WeightVector& v);

// The training set of one pair in the layout the cost loops want. Immutable after
// construction; its const methods keep no shared scratch, so several threads may use one
// problem at once (and the 8 pairs of a rig may be calibrated in parallel by the caller).
class CalibrationProblem {
 public:
  // Throws metrack::Error when fewer than 27 samples remain (the message names the
  // counts of valid, skipped and out-of-range samples).
  explicit CalibrationProblem(std::span<const TrainingSample> samples,
                              double max_distance_m = std::numeric_limits<double>::infinity());

  std::size_t sample_count() const { return truth_m_.size(); }
  std::size_t skipped_count() const { return skipped_; }
  std::size_t excluded_count() const { return excluded_; }

  // c(w) in m^2.
  double cost_m2(const PairWeights& w) const;
  // c(w) and dc/dw (27 entries, same order as the weights) in one pass.
  double cost_and_gradient(const PairWeights& w, PairWeights& gradient) const;
  // Residuals rho_n = r^_n - r_n (m; c = mean rho^2) and Jacobian d rho_n / d w_j.
  void residuals_and_jacobian(const PairWeights& w, Eigen::VectorXd& residuals_m,
                              Jacobian& jacobian) const;
  // Gauss-Newton normal equations without forming J: jtj = J^T J / N, jtr = J^T rho / N.
  // Returns c(w). (Then dc/dw = 2 jtr and the Gauss-Newton Hessian of c is 2 jtj.)
  double normal_equations(const PairWeights& w, NormalMatrix& jtj, WeightVector& jtr) const;

  // Structure-of-arrays storage, read by LineCost: theta_row(3k + c)[n] = theta~_{ck} of
  // sample n, i.e. component c of coil k's column.
  const double* theta_row(int index) const { return theta_.data() + index * sample_count(); }
  const double* truth_m() const { return truth_m_.data(); }

 private:
  std::vector<double> theta_;    // 9 x N, see theta_row
  std::vector<double> truth_m_;  // N
  std::size_t skipped_ = 0;
  std::size_t excluded_ = 0;
};

// c(w - alpha d) for many alpha at fixed w and direction d. With u_k = W_k theta~_k,
// v_k = D_k theta~_k and s = sum ||u_k||^2 at w,
//   sum ||(W_k - alpha D_k) theta~_k||^2 = s (1 + h),  h = alpha beta + alpha^2 gamma,
//   beta = -2 sum u_k.v_k / s,  gamma = sum ||v_k||^2 / s,
// so r^(alpha) = r^(0) (1 + h)^(-1/6). prepare() computes r^(0), beta and gamma per
// sample; each alpha then costs a degree-8 polynomial per sample where |h| <= 0.02 (the
// accepted steps of a descent under way) and one sixth root elsewhere. Agrees with
// CalibrationProblem::cost_m2(w - alpha d) to round-off (a few ulp relative), which is
// what the paper's line search needs. One LineCost per thread.
class LineCost {
 public:
  // Allocates once; prepare() on a problem of the same size allocates nothing. Keeps a
  // pointer to the problem's reference distances: `problem` must outlive the cost_m2()
  // calls until the next prepare().
  void prepare(const CalibrationProblem& problem, const PairWeights& w,
               const PairWeights& direction);
  // The descent's fused step: c(w) and its gradient (as CalibrationProblem::
  // cost_and_gradient, equal to round-off), then prepare(problem, w, gradient) reusing
  // the per-sample r^ and s of that pass, which saves a third of prepare(). Returns c(w).
  double prepare_descent(const CalibrationProblem& problem, const PairWeights& w,
                         PairWeights& gradient);
  // Returns c(w - alpha d) in m^2. If a partial sum already proves the cost exceeds
  // stop_above_m2, returns +infinity early instead: rejected line-search trials with a
  // large alpha then stop after a small part of the data.
  double cost_m2(double alpha,
                 double stop_above_m2 = std::numeric_limits<double>::infinity()) const;

  // Where c(w - alpha d) lies against `bound_m2` when a bound settles it without a pass
  // over the data (O(1)): below (cost_m2(alpha) <= bound_m2 for certain), above
  // (cost_m2(alpha) > bound_m2 for certain), or unknown (then only cost_m2 can tell).
  // From sums that prepare() collects per sample, with e = r^(0) - r and
  // (1 + h)^(-1/6) = 1 + c1 h + c2 h^2 + R(h):
  //   N c(alpha) = sum e^2 + 2 sum e r^(0) (c1 h + c2 h^2) + c1^2 sum r^(0)^2 h^2 + rest,
  // a polynomial of degree 4 in alpha, and a rigorous bound on the rest (the series' tail
  // for |h| <= H <= 1/2, from sum r^(0)^2 |h|^3 <= H sum r^(0)^2 h^2 bounds) plus the round-off of
  // these sums and of cost_m2 itself (64 eps N times every term's magnitude). "Certain"
  // means the margin exceeds that bound, so the verdict is the one cost_m2(alpha) would
  // give: a line search that asks this first takes the same decisions, bit for bit.
  enum class Verdict { below, above, unknown };
  Verdict compare(double alpha, double bound_m2) const;

 private:
  void resize(std::size_t n);
  void finish(const CalibrationProblem& problem, const PairWeights& w,
              const PairWeights& direction);

  struct BlockBounds {
    double beta_abs_max, gamma_max;  // per block of samples: bounds |h| for a given alpha
  };
  std::vector<double> beta_;
  std::vector<double> gamma_;
  std::vector<double> rhat0_m_;  // r^ at alpha = 0
  std::vector<BlockBounds> block_bounds_;
  // Sums over all samples for compare(), with e = r^(0) - r, a = e r^(0), q = r^(0)^2:
  struct RaySums {
    double e2 = 0.0;                            // sum e^2
    double a_b = 0.0, a_g = 0.0;                // sum a beta, a gamma
    double a_bb = 0.0, a_bg = 0.0, a_gg = 0.0;  // sum a beta^2, beta gamma, gamma^2
    double q_bb = 0.0, q_bg = 0.0, q_gg = 0.0;  // sum q beta^2, ...
    double abs_a = 0.0, q = 0.0;                // sum |a|, sum q
    double q_abs_bg = 0.0;                      // sum q |beta gamma|
    double abs_e_max = 0.0, r_min = std::numeric_limits<double>::infinity();
    double beta_abs_max = 0.0, gamma_abs_max = 0.0;
  };
  RaySums ray_{};
  const double* truth_m_ = nullptr;  // the problem's, see prepare()
};

}  // namespace metrack::calibration
