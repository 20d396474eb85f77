#include "core/field.h"

#include <cmath>

#include "core/units.h"

namespace metrack {

double wrap_pi(double a) {
  a = std::remainder(a, kTwoPi);  // [-pi, pi]
  return a <= -kPi ? a + kTwoPi : a;
}

double wrap_half_pi(double a) {
  a = std::remainder(a, kPi);  // [-pi/2, pi/2]
  return a <= -kPi / 2 ? a + kPi : a;
}

PairRatios phase_rotation(const Eigen::Matrix3d& phase_rad) {
  PairRatios r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) at(r, i, j) = std::polar(1.0, -phase_rad(i, j));
  return r;
}

SignedField signed_field(const PairRatios& z, const Eigen::Matrix3d& scale,
                         const Eigen::Matrix3d& phase_rad) {
  return signed_field_rotated(z, scale, phase_rotation(phase_rad));
}

SignedField signed_field_rotated(const PairRatios& z, const Eigen::Matrix3d& scale,
                                 const PairRatios& unit_rotation) {
  SignedField f;
  double weighted = 0.0, weight = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const std::complex<double> v = at(z, i, j);
      const std::complex<double> rotated = v * at(unit_rotation, i, j);
      const double w = std::norm(v);
      const double magnitude = std::sqrt(w) * scale(i, j);
      f.theta(i, j) = rotated.real() < 0.0 ? -magnitude : magnitude;
      // Angle to the axis, modulo pi: atan of the ratio lies in [-pi/2, pi/2].
      const double residual =
          rotated.real() != 0.0 ? std::atan(rotated.imag() / rotated.real())
                                : (rotated.imag() == 0.0 ? 0.0 : kPi / 2);
      f.phase_residual_rad(i, j) = residual;
      weighted += w * residual * residual;
      weight += w;
    }
  }
  f.phase_residual_rms_rad = weight > 0.0 ? std::sqrt(weighted / weight) : 0.0;
  return f;
}

double field_norm_unsigned(const PairRatios& z, const Eigen::Matrix3d& scale) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) sum += std::norm(at(z, i, j)) * scale(i, j) * scale(i, j);
  return std::sqrt(sum);
}

}  // namespace metrack
