#include "core/distance.h"

#include <cmath>

namespace metrack {

PairWeights identity_weights() {
  PairWeights w{};
  for (int k = 0; k < 3; ++k)
    for (int r = 0; r < 3; ++r) w[9 * k + 3 * r + r] = 1.0;
  return w;
}

double distance_from_norm(double norm) {
  if (!(norm > 0.0) || !std::isfinite(norm)) return std::numeric_limits<double>::quiet_NaN();
  return std::pow(kPhiNormSquared, 1.0 / 6.0) / std::cbrt(norm);
}

double distance_from_field(const Eigen::Matrix3d& theta) {
  return distance_from_norm(theta.norm());
}

Eigen::Matrix3d apply_weights(const Eigen::Matrix3d& theta, const PairWeights& w) {
  Eigen::Matrix3d out;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> wk(&w[9 * k]);
    out.col(k) = wk * theta.col(k);
  }
  return out;
}

double calibrated_distance(const Eigen::Matrix3d& theta, const PairWeights& w) {
  return distance_from_field(apply_weights(theta, w));
}

}  // namespace metrack
