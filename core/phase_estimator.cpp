#include "core/phase_estimator.h"

#include <cmath>

namespace metrack {

void PhaseEstimator::add(const PairRatios& z) {
  for (int k = 0; k < 9; ++k) sum_squares_[k] += z[k] * z[k];
  ++frames_;
}

void PhaseEstimator::merge(const PhaseEstimator& other) {
  for (int k = 0; k < 9; ++k) sum_squares_[k] += other.sum_squares_[k];
  frames_ += other.frames_;
}

void PhaseEstimator::reset() { *this = PhaseEstimator{}; }

Eigen::Matrix3d PhaseEstimator::estimate(const Eigen::Matrix3d& prior_rad) const {
  Eigen::Matrix3d phi = prior_rad;
  if (frames_ == 0) return phi;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const std::complex<double> s = at(sum_squares_, i, j);
      if (std::abs(s) == 0.0) continue;
      const double axis = 0.5 * std::arg(s);  // modulo pi
      phi(i, j) = prior_rad(i, j) + wrap_half_pi(axis - prior_rad(i, j));
    }
  }
  return phi;
}

}  // namespace metrack
