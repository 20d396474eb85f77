#pragma once
// What both calibration optimizers (paper_gd.h, levenberg_marquardt.h) return, and
// their progress/cancel hook.
#include <functional>
#include <string_view>
#include <vector>

#include "core/distance.h"

namespace metrack::calibration {

enum class StopReason {
  converged,           // improvement below the tolerance (or no further decrease possible)
  max_iterations,      // iteration budget spent
  line_search_failed,  // paper GD: no Armijo step with alpha > min_step
  cancelled,           // the progress callback returned false
};

std::string_view to_string(StopReason reason);

// Called after every accepted iteration with the number of iterations done so far
// (1, 2, ...) and the cost in m^2 at the current weights. Return false to cancel: the
// optimizer then returns at once with the best weights so far. Runs on the
// optimizer's thread; it must not call back into the optimizer.
using ProgressCallback = std::function<bool(int iteration, double cost_m2)>;

struct FitResult {
  PairWeights weights{};        // the best weights seen (lowest cost)
  double cost_before_m2 = 0.0;  // c at the start weights
  double cost_after_m2 = 0.0;   // c at `weights`
  int iterations = 0;           // accepted iterations (steps taken)
  StopReason stop_reason = StopReason::converged;
  // One entry per accepted iteration. Paper GD: the accepted step size alpha; LM: the
  // damping lambda the accepted step was solved with.
  std::vector<double> step_sizes;
  std::vector<double> costs_m2;  // cost after each accepted iteration
  // Per accepted iteration, how many step sizes were tried. Paper GD: alpha(0), rho
  // alpha(0), ... up to the accepted one, so m + 1 for alpha = alpha(0) rho^m: proof that
  // every line search restarted at alpha(0). LM: damping values tried.
  std::vector<int> trials;
  long long cost_evaluations = 0;  // passes over the data evaluating c (effort figure)
};

}  // namespace metrack::calibration
