#pragma once
// Signed, normalized field matrix of one actuator-sensor pair
// (docs/dev/architecture.md#signed-field-matrix).
//   z_ij      = X_ij / I_j                     (element i at coil j's carrier over coil j's current)
//   theta_ij  = s_ij |z_ij| 2 pi / (mu0 K_j S_i),  s_ij = sign Re(z_ij exp(-j phi_ij))
// The magnitude never depends on phi (a wrong phi may flip a sign, never shrink
// an entry). The health figure is the angle between z_ij and its axis phi_ij.
#include <array>
#include <complex>

#include <Eigen/Core>

namespace metrack {

// Row i = sensor element (x, y, z), column j = coil of the actuator (x, y, z).
using PairRatios = std::array<std::complex<double>, 9>;  // index 3*i + j

inline std::complex<double>& at(PairRatios& z, int i, int j) { return z[3 * i + j]; }
inline const std::complex<double>& at(const PairRatios& z, int i, int j) { return z[3 * i + j]; }

struct SignedField {
  Eigen::Matrix3d theta = Eigen::Matrix3d::Zero();           // 1/m^3
  Eigen::Matrix3d phase_residual_rad = Eigen::Matrix3d::Zero();  // per entry, in (-pi/2, pi/2]
  double phase_residual_rms_rad = 0.0;  // |z|^2-weighted RMS over the nine entries
};

// scale_ij = 2 pi / (mu0 K_j S_i) in A*m^3/(V) turns |z| into 1/r^3 units.
SignedField signed_field(const PairRatios& z, const Eigen::Matrix3d& scale,
                         const Eigen::Matrix3d& phase_rad);

// The same with exp(-j phi_ij) precomputed (the per-frame path).
SignedField signed_field_rotated(const PairRatios& z, const Eigen::Matrix3d& scale,
                                 const PairRatios& unit_rotation);
PairRatios phase_rotation(const Eigen::Matrix3d& phase_rad);

// The same magnitudes, unsigned: enough for a sign-free distance.
double field_norm_unsigned(const PairRatios& z, const Eigen::Matrix3d& scale);

// Wraps an angle to (-pi/2, pi/2]: the distance of a phase to an axis (mod pi).
double wrap_half_pi(double angle_rad);
// Wraps to (-pi, pi].
double wrap_pi(double angle_rad);

}  // namespace metrack
