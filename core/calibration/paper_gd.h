#pragma once
// The paper's spatial calibration optimizer, exactly as published (paper section 2.3,
// eqs. 14-17; docs/dev/architecture.md#calibration):
//   w(k+1) = w(k) - alpha g(k),  g = dc/dw analytic                      (eq. 15)
//   backtracking: alpha(0) = 1000, alpha(m+1) = rho alpha(m), rho = 0.8   (eq. 16)
//     in EVERY iteration alpha restarts at alpha(0);
//   accept the first alpha with c(w - alpha g) <= c(w) - sigma alpha g^T g,
//     sigma = 1e-4                                                        (eq. 17, Armijo)
//   stop when c(k) - c(k+1) < 1e-15 m^2 or after 2000 iterations; an iteration whose
//   line search finds no Armijo step with alpha > 1e-20 ends the descent.
// Line-search trials are first compared with the Armijo bound by LineCost::compare, an
// O(1) polynomial in alpha with a rigorous error bound that settles a trial only when an
// evaluation would decide it the same way (most trials: on the bench's gait data 69 of
// ~17,400 need a pass); the rest are evaluated with LineCost (the same cost, a few ulp
// apart, but a polynomial per sample instead of a root). An accepted step is confirmed with a full
// pass over the data, which also yields the next gradient, and if the confirmation fails
// at round-off level the search just continues with rho alpha. So every accepted step
// satisfies Armijo for the full cost (equal to CalibrationProblem::cost_m2 to ~1e-15
// relative); only a trial within round-off of the Armijo bound could be decided otherwise
// than by an exact evaluation.
#include "core/calibration/calibration_model.h"
#include "core/calibration/fit_result.h"

namespace metrack::calibration {

struct PaperGdOptions {
  PairWeights start = identity_weights();
  double initial_step = 1000.0;       // alpha(0), eq. 16
  double step_shrink = 0.8;           // rho, eq. 16
  double armijo_sigma = 1e-4;         // sigma, eq. 17
  double min_improvement_m2 = 1e-15;  // converged once c(k) - c(k+1) is below this
  int max_iterations = 2000;
  double min_step = 1e-20;  // line search gives up when alpha drops to this or below
};

// Runs the descent on `problem`. Throws metrack::Error if the options are unusable
// (non-finite start weights, a start cost that is not finite, rho outside (0, 1), ...).
// Iterations count accepted steps; an iteration whose line search fails is not counted.
// `FitResult::step_sizes` holds the accepted alpha of every iteration and
// `FitResult::trials` how many alphas its line search tried (m + 1 for alpha(0) rho^m).
// The progress callback runs after every accepted iteration.
FitResult paper_gradient_descent(const CalibrationProblem& problem,
                                 const PaperGdOptions& options = {},
                                 const ProgressCallback& progress = {});

}  // namespace metrack::calibration
