#pragma once
// Orientation calibration of one pair (docs/dev/architecture.md#pose-calibration): a map of the
// measured in-phase field matrix y (elements x coils, 1/m^3; core/estimator/pose_fit.h) onto the
// field an ideal pair would give,
//   y_cal = left * y * right,
// learnt against the optical reference's poses. Why this form: what the rig's nominal constants
// leave out of y is, to first order, a linear mix of its rows and of its columns: the elements'
// true axes and sensitivities (and their gains at the carriers) act on the rows, y = E^T F, the
// coils' true axes and moments on the columns, F C, and a fixed offset between the nodes' and
// the reference's frames is a rotation on either side (Phi(Q e) = Q Phi(e) Q^T). The distance
// calibration (core/calibration/calibration_model.h) cannot learn it: its cost is invariant
// under a rotation of each coil's weights.
//
// The fit is the maximum-likelihood one: the reference's pose is precise (sub-millimetre), the
// field carries the noise, so it fits the measured field by the ideal field of the reference's
// pose, y_n ~ A F_n B, each entry weighted by its own noise (core/estimator/pose_fit.h,
// entry_noise_shape), and the map is its inverse: left = A^-1, right = B^-1. (Fitting
// left y right ~ F instead puts the noise in the regressors, which biases the map.) The
// residual is bilinear in (A, B): Gauss-Newton on their 18 entries from the identity, with a
// weak prior (PoseMapOptions::prior_sd) that also fixes the scale the product leaves free.
//
// What the training poses must cover: all of the map's 17 combinations. One pair's gait does
// not (the knee turns about one axis): a map fitted on it fits the frames' model error in the
// directions gait hardly moves, and an independent gait then loses up to 0.8 degrees where
// the hardware is ideal (docs/results/accuracy.md#orientation-calibration). A wand recording
// of the pair (directions over the sphere, orientations over SO(3)) determines every one.
#include <cstddef>
#include <span>

#include <Eigen/Core>

namespace metrack::calibration {

struct PoseMap {
  Eigen::Matrix3d left = Eigen::Matrix3d::Identity();   // acts on the rows (elements)
  Eigen::Matrix3d right = Eigen::Matrix3d::Identity();  // acts on the columns (coils)
};

inline Eigen::Matrix3d apply(const PoseMap& m, const Eigen::Matrix3d& field) {
  return m.left * field * m.right;
}

// Each entry's noise after the map, the entries' noise taken independent:
// sigma'_ij^2 = sum_kl left_ik^2 sigma_kl^2 right_lj^2 (the map's mixing makes the mapped
// entries' noise slightly correlated; for a map near the identity that is second order).
Eigen::Matrix3d map_noise(const PoseMap& m, const Eigen::Matrix3d& sigma);

struct PoseTrainingSample {
  Eigen::Matrix3d field = Eigen::Matrix3d::Zero();  // measured in-phase field y, 1/m^3
  Eigen::Vector3d true_offset_m = Eigen::Vector3d::Zero();  // reference: sensor in actuator frame
  Eigen::Matrix3d true_rotation = Eigen::Matrix3d::Identity();  // reference: the paper's R
  // Each entry's noise (any scale common to all samples); not positive: every entry of this
  // sample weighs 1 / ||F||_F (relative errors).
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
};

struct PoseMapFit {
  PoseMap map;
  std::size_t samples = 0;   // used (finite field, positive distance)
  std::size_t skipped = 0;   // non-finite or empty, left out
  int iterations = 0;
  // sqrt(mean ||y_cal - F||^2 / ||F||^2) before (identity) and after the map.
  double relative_rms_before = 0.0, relative_rms_after = 0.0;
  // The weighted cost per entry, sum ((y - A F B) / sigma)^2 / (9 N), before and after.
  double chi2_per_entry_before = 0.0, chi2_per_entry_after = 0.0;
};

struct PoseMapOptions {
  int max_iterations = 50;
  double tolerance = 1e-12;  // stop when the cost changes by less than this share
  // The prior on the map: each entry of A and B is the identity's give or take this
  // (the hardware's tolerances: elements' axes within a few degrees, gains within a few
  // percent; docs/dev/decisions/0044-the-orientation-calibration.md). It keeps the
  // combinations that a narrow set of poses (one pair's gait) hardly determines where the
  // hardware puts them, instead of letting them fit the frames' model error. 0: no prior.
  double prior_sd = 0.05;
};

// Throws metrack::Error with fewer than 9 usable samples (each gives 9 equations; the map
// has 17 free numbers), or, without a prior, when the samples do not determine the map
// (rank-deficient normal equations: e.g. one pose only).
PoseMapFit fit_pose_map(std::span<const PoseTrainingSample> samples, const PoseMapOptions& options = {});

}  // namespace metrack::calibration
