#pragma once
// Distance from a normalized field matrix (paper eqs. 7, 8 and 12;
// docs/dev/architecture.md#distance).
//   r = (3/2)^(1/6) / ||Theta||_F^(1/3)                         (uncalibrated, sign-free)
//   r = (3/2)^(1/6) / (sum_k ||W_k theta_k||^2)^(1/6)            (calibrated, 27 weights)
// ||Phi(e)||_F^2 = 3/2 for every unit e, which is where the constant comes from.
#include <array>
#include <limits>

#include <Eigen/Core>

namespace metrack {

// weights[9k + 3r + c] is row r, column c of W_k for coil k (the paper's order).
using PairWeights = std::array<double, 27>;

PairWeights identity_weights();

inline constexpr double kPhiNormSquared = 1.5;

// NaN when the norm is zero or not finite.
double distance_from_norm(double frobenius_norm);
double distance_from_field(const Eigen::Matrix3d& theta);
// Columns W_k theta_k.
Eigen::Matrix3d apply_weights(const Eigen::Matrix3d& theta, const PairWeights& w);
double calibrated_distance(const Eigen::Matrix3d& theta, const PairWeights& w);

}  // namespace metrack
