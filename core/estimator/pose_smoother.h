#pragma once
// Zero-phase smoothing of a pair's pose series over frames, on the rotation group
// (docs/dev/architecture.md#pose-bound): the offline temporal stage of the weighted pose.
//
// Each frame's rotation is the weighted mean of its neighbours' in the tangent space at
// its own: d_m = log(R_m R_k^T), R_k <- exp(sum h d_m / sum h) R_k, twice (a Karcher
// mean's Gauss–Newton steps; the second corrects the first's linearization). The weights
// h are a windowed-sinc low-pass (core/estimator/field_smoother.h, lowpass_taps),
// renormalized over the valid neighbours, as the field smoother does at n/a frames and
// the ends. Rotation matrices, not quaternions, so no sign of q can differ between frames.
// Positions: the dipole's field is even in p, so each neighbour's p is first turned to the
// side of the frame's own (hemisphere consistent over time), then averaged with the same
// weights. A frame more than max_jump_rad from both its valid neighbours (no limb turns
// that fast in one frame, ~10 ms) is an outlier: it keeps its own pose but is left out of
// its neighbours' means, so that a frame posed wrongly does not drag them.
// Core: no I/O, no threads.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace metrack::estimator {

struct PoseSample {
  bool valid = false;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // the paper's R (core/pose.h)
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();      // either sign
};

struct PoseSmootherOptions {
  // Gait's knee motion lies below ~6 Hz (docs/results/accuracy.md#full-relative-pose).
  double cutoff_hz = 6.0;
  double frame_rate_hz = 93.75;
  int half_taps = 40;
  double kaiser_beta = 6.0;
  double max_jump_rad = 0.17;  // 10 degrees in one frame: ~940 degrees/s
};

// Throws metrack::Error for options lowpass_taps refuses. An n/a frame stays n/a.
std::vector<PoseSample> smooth_poses(const std::vector<PoseSample>& poses,
                                     const PoseSmootherOptions& options = {});

}  // namespace metrack::estimator
