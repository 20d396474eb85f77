#pragma once
// Synthetic training data for the calibration tests and benchmarks: ideal dipole field
// matrices (paper eq. 4, core/pose.h) for random positions and orientations, distorted
// per coil column as theta~_k = D_k^-1 theta_k (paper eqs. 9, 10). With W_k = D_k the
// model is exact: calibrated distances equal the truth.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "core/calibration/calibration_model.h"
#include "core/pose.h"
#include "core/sim/random.h"
#include "core/units.h"

namespace metrack::calibration::testing {

using Distortions = std::array<Eigen::Matrix3d, 3>;  // D_x, D_y, D_z

inline Eigen::Matrix3d random_rotation(sim::Rng& rng) {
  Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  q.normalize();
  return q.toRotationMatrix();
}

inline Eigen::Vector3d random_unit_vector(sim::Rng& rng) {
  Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
  while (v.norm() < 1e-6) v = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
  return v.normalized();
}

// D_k = diag(1 + gain error) * (I + tilt): per-element gains spread by gain_spread
// (relative, 1 sigma) and every element's sensitive axis tilted by about tilt_deg
// (1 sigma, off-diagonal entries), different for each coil column k (a frequency-
// dependent distortion, as the paper motivates eq. 10).
inline Distortions random_distortions(sim::Rng& rng, double gain_spread = 0.03,
                                      double tilt_deg = 3.0) {
  Distortions d;
  const double tilt = deg_to_rad(tilt_deg);
  for (Eigen::Matrix3d& dk : d) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (r != c) m(r, c) = tilt * rng.normal();
    Eigen::Vector3d gains;
    for (int r = 0; r < 3; ++r) gains(r) = 1.0 + gain_spread * rng.normal();
    dk = gains.asDiagonal() * m;
  }
  return d;
}

// The exact weights of a distortion: W_k = D_k.
inline PairWeights exact_weights(const Distortions& d) {
  PairWeights w{};
  for (int k = 0; k < 3; ++k)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) w[9 * k + 3 * r + c] = d[k](r, c);
  return w;
}

// n samples at distances uniform in [r_min_m, r_max_m], directions and orientations
// uniform. noise_per_m3 adds white noise of that standard deviation (1/m^3) to every
// entry of theta~, like a fixed magnetic noise floor (relatively worst far away).
inline std::vector<TrainingSample> make_samples(const Distortions& d, std::size_t n, sim::Rng& rng,
                                                double r_min_m = 0.1, double r_max_m = 0.6,
                                                double noise_per_m3 = 0.0) {
  std::array<Eigen::Matrix3d, 3> d_inv;
  for (int k = 0; k < 3; ++k) d_inv[k] = d[k].inverse();
  std::vector<TrainingSample> samples(n);
  for (TrainingSample& s : samples) {
    const double r = rng.uniform(r_min_m, r_max_m);
    const Eigen::Matrix3d theta =
        dipole_field_matrix(r * random_unit_vector(rng), random_rotation(rng));
    for (int k = 0; k < 3; ++k) s.theta.col(k) = d_inv[k] * theta.col(k);
    if (noise_per_m3 > 0.0)
      for (int i = 0; i < 9; ++i) s.theta(i) += noise_per_m3 * rng.normal();
    s.true_distance_m = r;
  }
  return samples;
}

// Gait-like geometry: the pair stays near one relative position and orientation (a
// shank actuator seen from a thigh or a stationary sensor), so the samples cover a narrow
// cone of directions and orientations (spread_deg, 1 sigma per axis) at 0.2-0.5 m. The
// cost is then much worse conditioned than with wand data (all orientations), and the
// paper's GD needs its full 2000 iterations.
inline std::vector<TrainingSample> make_gait_like_samples(const Distortions& d, std::size_t n,
                                                          sim::Rng& rng, double spread_deg,
                                                          double noise_per_m3 = 0.0) {
  std::array<Eigen::Matrix3d, 3> d_inv;
  for (int k = 0; k < 3; ++k) d_inv[k] = d[k].inverse();
  const double spread = deg_to_rad(spread_deg);
  const Eigen::Vector3d mean_direction = Eigen::Vector3d(1.0, 0.3, 0.2).normalized();
  std::vector<TrainingSample> samples(n);
  for (TrainingSample& s : samples) {
    const double r = rng.uniform(0.2, 0.5);
    const Eigen::Vector3d direction =
        (mean_direction + spread * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()))
            .normalized();
    const Eigen::Matrix3d orientation =
        (Eigen::AngleAxisd(spread * rng.normal(), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(spread * rng.normal(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(spread * rng.normal(), Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    const Eigen::Matrix3d theta = dipole_field_matrix(r * direction, orientation);
    for (int k = 0; k < 3; ++k) s.theta.col(k) = d_inv[k] * theta.col(k);
    if (noise_per_m3 > 0.0)
      for (int i = 0; i < 9; ++i) s.theta(i) += noise_per_m3 * rng.normal();
    s.true_distance_m = r;
  }
  return samples;
}

// Weights near identity (perturbation of the given size per entry), for gradient checks.
inline PairWeights random_weights(sim::Rng& rng, double spread) {
  PairWeights w = identity_weights();
  for (double& x : w) x += spread * rng.normal();
  return w;
}

}  // namespace metrack::calibration::testing
