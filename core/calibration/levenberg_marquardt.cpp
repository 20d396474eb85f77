#include "core/calibration/levenberg_marquardt.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>

#include "core/error.h"

namespace metrack::calibration {

namespace {

void validate(const LevenbergMarquardtOptions& o) {
  if (!std::all_of(o.start.begin(), o.start.end(), [](double x) { return std::isfinite(x); }))
    throw Error("Levenberg-Marquardt: start weights must be finite");
  if (!(o.initial_damping > 0.0) || !std::isfinite(o.initial_damping))
    throw Error("Levenberg-Marquardt: initial_damping must be positive, got " +
                std::to_string(o.initial_damping));
  if (!(o.max_damping > o.initial_damping))
    throw Error("Levenberg-Marquardt: max_damping must exceed initial_damping");
  if (o.max_iterations < 0) throw Error("Levenberg-Marquardt: max_iterations must be >= 0");
}

// Marquardt's scaling diag(J^T J), floored so that a weight no sample excites (a zero
// column of J) still gets a positive diagonal and the system stays solvable.
WeightVector damping_scale(const NormalMatrix& jtj) {
  WeightVector d = jtj.diagonal();
  const double floor = std::max(d.maxCoeff(), 1e-300) * 1e-12;
  return d.cwiseMax(floor);
}

}  // namespace

FitResult levenberg_marquardt(const CalibrationProblem& problem,
                              const LevenbergMarquardtOptions& options,
                              const ProgressCallback& progress) {
  validate(options);
  FitResult result;
  PairWeights w = options.start;
  NormalMatrix jtj;
  WeightVector jtr;
  problem.normal_equations(w, jtj, jtr);
  double cost = problem.cost_m2(w);
  result.cost_evaluations = 1;
  if (!std::isfinite(cost))
    throw Error("Levenberg-Marquardt: the start weights give a non-finite cost (" +
                std::to_string(cost) + ")");
  result.cost_before_m2 = cost;
  result.weights = w;
  result.cost_after_m2 = cost;
  if (options.max_iterations == 0) {
    result.stop_reason = StopReason::max_iterations;
    return result;
  }

  double lambda = options.initial_damping;
  double nu = 2.0;  // Nielsen's growth factor for consecutive rejections
  Eigen::LLT<NormalMatrix> llt;
  while (true) {
    // Inner loop: raise the damping until a step lowers the cost.
    const WeightVector scale = damping_scale(jtj);
    bool accepted = false;
    double lambda_used = lambda;
    PairWeights w_try{};
    double cost_try = cost;
    int trials = 0;
    while (lambda <= options.max_damping) {
      ++trials;
      NormalMatrix m = jtj;
      m.diagonal() += lambda * scale;
      llt.compute(m);
      if (llt.info() == Eigen::Success) {
        const WeightVector delta = llt.solve(-jtr);
        w_try = to_weights(to_vector(w) + delta);
        cost_try = problem.cost_m2(w_try);
        ++result.cost_evaluations;
        if (cost_try < cost) {
          // Gain ratio: actual over predicted decrease of c (c ~ c + 2 jtr.d + d.jtj.d).
          const double predicted = -(2.0 * jtr.dot(delta) + delta.dot(jtj * delta));
          const double gain = predicted > 0.0 ? (cost - cost_try) / predicted : 0.0;
          lambda_used = lambda;
          lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
          nu = 2.0;
          accepted = true;
          break;
        }
      }
      lambda *= nu;
      nu *= 2.0;
    }
    if (!accepted) {
      // Even a tiny, steepest-descent-like step does not lower c: a minimum to round-off.
      result.stop_reason = StopReason::converged;
      break;
    }

    const double improvement_m2 = cost - cost_try;
    const double cost_old = cost;
    w = w_try;
    // Keep cost_m2's value (not normal_equations' own sum, equal to round-off) so that
    // every comparison of costs uses one and the same evaluation.
    cost = cost_try;
    problem.normal_equations(w, jtj, jtr);
    ++result.cost_evaluations;
    ++result.iterations;
    result.step_sizes.push_back(lambda_used);
    result.costs_m2.push_back(cost);
    result.trials.push_back(trials);
    result.weights = w;
    result.cost_after_m2 = cost;

    const bool keep_going = !progress || progress(result.iterations, cost);
    if (improvement_m2 <= options.min_relative_improvement * cost_old) {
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
