#pragma once
// Noise-weighted pose of one pair's frame (docs/dev/architecture.md#pose-bound): the pose
// (p, R) that minimizes sum_ij ((y_ij - F_ij(p, R)) / sigma_ij)^2, F = R G(p) the dipole's field
// matrix (core/pose.h), y the field projected on each entry's phase axis, sigma_ij its own
// noise. Levenberg–Marquardt on SO(3) x R^3 (R -> exp([d]x) R, p -> p + dp), started from the
// closed form (core/pose.h, pose_from_field). With Gaussian noise this is the maximum-likelihood
// pose and reaches the Cramér–Rao bound (core/pose_bound.h) where the noise is small.
//
// Why the projection: the paper's signed field takes |z|, which adds the quadrature noise to
// every entry (twice the in-phase noise power, and a bias of weak entries away from zero);
// with absolute phases (from characterization) the in-phase part alone carries the field.
// The hemisphere rule of decision 0019 is kept: the field is even in p, the fit's direction
// is reported with the canonical sign of RelativePose and placed by hemisphere_position.
#include <vector>

#include <Eigen/Core>

#include "core/field.h"
#include "core/pose.h"
#include "core/rig.h"

namespace metrack::estimator {

// y_ij = Re(z_ij exp(-j phi_ij)) * scale_ij (1/m^3): the in-phase signed field.
Eigen::Matrix3d projected_field(const PairRatios& z, const Eigen::Matrix3d& scale,
                                const PairRatios& unit_rotation);

// Each entry's in-phase noise from its element's noise probes (core/pipeline.h):
//   sigma_ij^2 = probe_power_i * shape_ij / |I_j|^2,  probe_power_i = mean |X_probe|^2 (V^2),
//   shape_ij = scale_ij^2 / 2 * n_i(f_j) / mean_probes n_i(f_p),
//   n_i(f) = thermal_share + (1 - thermal_share) / |H_s,i(f)|^2.
// The halving: a complex phasor's noise power is split between its in-phase and quadrature
// parts. n(f): after the equalizer, noise that entered with the field (thermal-mechanical)
// is flat, while the electronic noise rises as 1/|H_s| away from resonance (elements and
// carriers far from resonance are up to ~10x noisier). The rig does not say how the two
// share the noise at resonance: thermal_share is that share (the paper's elements, and the
// simulator, have about half each).
Eigen::Matrix3d entry_noise_shape(const Rig& rig, int actuator, int sensor,
                                  const std::vector<double>& probes_hz, double thermal_share = 0.5);

struct PoseFitOptions {
  int max_iterations = 30;
  // A frame is posed when the fit's residual ||y - F||_F is at most this share of ||y||_F:
  // what the closed form's rotation test (orthogonality error below 0.2 over sqrt(3)
  // per unit of |R|) allows, and what a sign error (one entry flipped) exceeds.
  double max_relative_residual = 0.12;
};

struct PoseFitResult {
  RelativePose pose;  // rotation_valid: converged and within max_relative_residual
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // the fit's p (sign as started)
  double chi2 = 0.0;               // sum of squared weighted residuals at the end
  double relative_residual = 0.0;  // ||y - F||_F / ||y||_F
  int iterations = 0;
  bool converged = false;
};

// sigma: each entry's noise (any common scale; entries <= 0 or non-finite make
// every weight 1, e.g. noiseless data).
PoseFitResult fit_pose(const Eigen::Matrix3d& field, const Eigen::Matrix3d& sigma,
                       const PoseFitOptions& options = {});

}  // namespace metrack::estimator
