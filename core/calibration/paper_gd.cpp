#include "core/calibration/paper_gd.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace metrack::calibration {

namespace {

void validate(const PaperGdOptions& o) {
  if (!std::all_of(o.start.begin(), o.start.end(), [](double x) { return std::isfinite(x); }))
    throw Error("paper GD: start weights must be finite");
  if (!(o.initial_step > 0.0) || !std::isfinite(o.initial_step))
    throw Error("paper GD: initial_step must be positive, got " + std::to_string(o.initial_step));
  if (!(o.step_shrink > 0.0 && o.step_shrink < 1.0))
    throw Error("paper GD: step_shrink must be in (0, 1), got " + std::to_string(o.step_shrink));
  if (!(o.armijo_sigma > 0.0 && o.armijo_sigma < 1.0))
    throw Error("paper GD: armijo_sigma must be in (0, 1), got " + std::to_string(o.armijo_sigma));
  if (!(o.min_step >= 0.0)) throw Error("paper GD: min_step must be >= 0");
  if (o.max_iterations < 0) throw Error("paper GD: max_iterations must be >= 0");
}

}  // namespace

FitResult paper_gradient_descent(const CalibrationProblem& problem, const PaperGdOptions& options,
                                 const ProgressCallback& progress) {
  validate(options);
  FitResult result;
  PairWeights w = options.start;
  PairWeights g{};
  // c and g at w, and the ray w - alpha g prepared for the line search, in one call.
  LineCost line;
  double cost = line.prepare_descent(problem, w, g);
  result.cost_evaluations = 1;
  if (!std::isfinite(cost))
    throw Error("paper GD: the start weights give a non-finite cost (" + std::to_string(cost) +
                ")");
  result.cost_before_m2 = cost;
  result.weights = w;
  result.cost_after_m2 = cost;
  result.step_sizes.reserve(static_cast<std::size_t>(options.max_iterations));
  result.costs_m2.reserve(static_cast<std::size_t>(options.max_iterations));
  result.trials.reserve(static_cast<std::size_t>(options.max_iterations));

  if (options.max_iterations == 0) {
    result.stop_reason = StopReason::max_iterations;
    return result;
  }

  PairWeights w_next{};
  PairWeights g_next{};
  while (true) {
    double gtg = 0.0;
    for (const double x : g) gtg += x * x;
    if (gtg == 0.0) {  // a stationary point: no step can satisfy Armijo strictly
      result.stop_reason = StopReason::converged;
      break;
    }

    // Backtracking from alpha(0) in every iteration (eq. 16) until Armijo (eq. 17).
    bool accepted = false;
    double cost_next = cost;
    double alpha = options.initial_step;
    int trials = 0;
    for (; alpha > options.min_step; alpha *= options.step_shrink) {
      const double bound = cost - options.armijo_sigma * alpha * gtg;
      ++trials;
      // Most trials are settled by the O(1) bound; only those it leaves open take a pass
      // over the data, with the same decision either way (LineCost::compare).
      const LineCost::Verdict verdict = line.compare(alpha, bound);
      if (verdict == LineCost::Verdict::above) continue;
      if (verdict == LineCost::Verdict::unknown) {
        ++result.cost_evaluations;
        if (!(line.cost_m2(alpha, bound) <= bound)) continue;
      }
      // Confirm with the full cost; this also yields g(k+1) and prepares the next
      // iteration's line (so the confirmation costs nothing extra when it succeeds).
      for (int j = 0; j < kWeightCount; ++j) w_next[j] = w[j] - alpha * g[j];
      cost_next = line.prepare_descent(problem, w_next, g_next);
      ++result.cost_evaluations;
      if (cost_next <= bound) {
        accepted = true;
        break;
      }
      // Round-off disagreement at the Armijo boundary: restore this iteration's line and
      // go on with rho alpha.
      line.prepare(problem, w, g);
    }
    if (!accepted) {
      result.stop_reason = StopReason::line_search_failed;
      break;
    }

    const double improvement_m2 = cost - cost_next;
    w = w_next;
    g = g_next;
    cost = cost_next;
    ++result.iterations;
    result.step_sizes.push_back(alpha);
    result.costs_m2.push_back(cost);
    result.trials.push_back(trials);
    // Armijo makes every accepted step a decrease, so the latest weights are the best.
    result.weights = w;
    result.cost_after_m2 = cost;

    // The natural stops take precedence over a cancel that arrives with the same
    // iteration: the work is finished either way.
    const bool keep_going = !progress || progress(result.iterations, cost);
    if (improvement_m2 < options.min_improvement_m2) {
      result.stop_reason = StopReason::converged;
      break;
    }
    if (result.iterations >= options.max_iterations) {
      result.stop_reason = StopReason::max_iterations;
      break;
    }
    if (!keep_going) {
      result.stop_reason = StopReason::cancelled;
      break;
    }
  }
  return result;
}

}  // namespace metrack::calibration
