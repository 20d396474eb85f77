#pragma once
// Second-order alternative to the paper's descent on the same cost, and much faster
// (docs/dev/architecture.md#calibration). Levenberg-Marquardt on the residuals rho_n = r^_n - r_n
// of eq. 14, with Marquardt's diagonal scaling and Nielsen's damping update:
//   (J^T J + lambda diag(J^T J)) delta = -J^T rho
// accepted when c(w + delta) < c(w). The normal equations are 27 x 27 (eq. 13) and are
// accumulated chunk-wise without storing J (see CalibrationProblem::normal_equations).
// The nine flat directions of the cost (W_k -> Q_k W_k, Q_k orthogonal) make J^T J
// singular; the damping term keeps the system positive definite.
// Every accepted step lowers the cost, so the final weights are the best seen.
#include "core/calibration/calibration_model.h"
#include "core/calibration/fit_result.h"

namespace metrack::calibration {

struct LevenbergMarquardtOptions {
  PairWeights start = identity_weights();
  int max_iterations = 200;
  double initial_damping = 1e-3;  // lambda, relative to diag(J^T J)
  // No decrease even with lambda this large means the steepest-descent step is below
  // round-off: the weights are a minimum to machine precision (StopReason::converged).
  double max_damping = 1e16;
  // Converged once a step lowers the cost by less than this fraction of it. Tight on
  // purpose: LM iterations are cheap, and its result must not be worse than the paper GD's.
  double min_relative_improvement = 1e-12;
};

// Throws metrack::Error for unusable options (non-finite start, non-finite start cost).
// FitResult::step_sizes holds the damping lambda of every accepted step, FitResult::trials
// how many damping values it took to find it. The progress callback runs after every
// accepted step.
FitResult levenberg_marquardt(const CalibrationProblem& problem,
                              const LevenbergMarquardtOptions& options = {},
                              const ProgressCallback& progress = {});

}  // namespace metrack::calibration
