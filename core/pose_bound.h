#pragma once
// The Cramér–Rao bound of one pair's relative pose (docs/dev/architecture.md#pose-bound): how
// precisely any unbiased estimator can know the sensor's position and orientation from one
// frame's signed field matrix, given each entry's own noise.
//
// Model: the measured field is F(p, R) + n with F = R G(p), G(p) = Phi(p/|p|) / |p|^3
// (core/pose.h, dipole_field_matrix), R the paper's rotation (rows = sensor axes in the
// actuator frame), p the sensor's offset in the actuator frame, and n_ij independent
// Gaussian with standard deviation sigma_ij (the noise of entry ij along its phase axis: the
// in-phase part of X_ij / I_j, in field units 1/m^3). Parameters: a small rotation d
// (R -> exp([d]x) R, radians; its norm is the angle of R_est^T R_true) and p (metres).
// Fisher information J = sum_ij (dF_ij/dtheta)(dF_ij/dtheta)^T / sigma_ij^2; CRB = J^-1.
#include <vector>

#include <Eigen/Core>

namespace metrack {

using PoseJacobian = Eigen::Matrix<double, 9, 6>;  // row 3i + j: entry (i, j); cols d, p
using PoseMatrix6 = Eigen::Matrix<double, 6, 6>;

// dF/d(d, p) at the pose (offset_m, rotation): analytic.
PoseJacobian pose_field_jacobian(const Eigen::Vector3d& offset_m, const Eigen::Matrix3d& rotation);

PoseMatrix6 pose_fisher_information(const Eigen::Vector3d& offset_m,
                                    const Eigen::Matrix3d& rotation,
                                    const Eigen::Matrix3d& sigma_field);

struct PoseBound {
  bool valid = false;  // false when J is singular (an entry without noise information)
  PoseMatrix6 covariance = PoseMatrix6::Zero();  // the CRB, [d (rad); p (m)]
  // The angle |d| and the position error |dp| of an efficient estimator:
  // root mean square (sqrt of the block's trace) and median (of the 3-D Gaussian's norm).
  double orientation_rms_rad = 0.0, orientation_median_rad = 0.0;
  double position_rms_m = 0.0, position_median_m = 0.0;
  double distance_sd_m = 0.0;  // of |p|, along the line of sight
};

PoseBound pose_bound(const Eigen::Vector3d& offset_m, const Eigen::Matrix3d& rotation,
                     const Eigen::Matrix3d& sigma_field);

// The same bound with every variance multiplied by `variance_factor` (an estimate
// averaged over frames: see smoothing_variance_factor).
PoseBound scaled_bound(const PoseBound& b, double variance_factor);

// One frame's pose quality where the pose was estimated (the live Pose view;
// docs/dev/architecture.md#pose-bound): the bound is the CRB at the estimated pose with the
// entries' noise as measured (root mean square angle and position error, radians and metres,
// cheap enough for every frame); the estimate scales it by the fit's reduced chi-square,
// chi2 / (9 - 6), chi2 = sum ((field - F(p, R)) / sigma)^2: where the field departs from the
// dipole model by more than its noise (model error, uncalibrated hardware, a disturbance) the
// estimate grows above the bound. It is an estimate of one frame's error, not a guarantee.
struct PoseQuality {
  bool valid = false;  // false without a usable noise estimate (sigma not positive)
  double bound_angle_rad = 0.0, bound_position_m = 0.0;
  double estimate_angle_rad = 0.0, estimate_position_m = 0.0;
  double reduced_chi2 = 0.0;
};

PoseQuality pose_quality(const Eigen::Matrix3d& field, const Eigen::Matrix3d& sigma_field,
                         const Eigen::Vector3d& offset_m, const Eigen::Matrix3d& rotation);

// The median of |x| for x ~ N(0, C), C 3 x 3 symmetric positive semi-definite:
// exact up to ~1e-4 relative (the distribution function of a weighted sum of
// chi-squares, by numerical inversion of its characteristic function).
double gaussian_norm_median(const Eigen::Matrix3d& c);

// How much of a frame's noise variance is left after smoothing frames with
// `taps` (symmetric FIR, sum 1): the frames' noise is correlated, because
// consecutive matched-filter windows (window_samples long, hop_samples apart)
// share samples; with white noise at the input, the correlation of frames m
// apart is max(0, 1 - |m| hop / window). Sum_k,l h_k h_l rho(k - l).
double smoothing_variance_factor(const std::vector<double>& taps, int hop_samples,
                                 int window_samples);
// The same for an ideal zero-phase low-pass of bandwidth B on the window's
// continuous output: T * integral_{-B}^{B} sinc^2(f T) df, T = window / fs.
// It is ~2 B T, not 2 B / frame rate: a frame already averages T of noise.
double ideal_lowpass_variance_factor(double bandwidth_hz, double window_s);

}  // namespace metrack
