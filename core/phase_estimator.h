#pragma once
// Element phases from the data (docs/dev/architecture.md#element-phases): over seconds of motion
// the ratios z_ij = X_ij/I_j of one entry lie on a line through the origin whose
// angle is phi_ij modulo pi. The principal axis of the samples is
// phi = arg(sum z^2) / 2 (the angle doubled turns the line into a point), which
// weights each frame by |z|^2, i.e. the strong-signal frames most.
// The remaining ambiguity (phi or phi + pi) is resolved towards a prior: the
// phase a mechanical resonator with the rig's parameters would show. That makes
// the choice repeatable across recordings; where the prior is wrong the sign of
// the entry is flipped consistently, which the distance does not see and the
// calibration weights absorb.
#include <Eigen/Core>

#include "core/field.h"

namespace metrack {

class PhaseEstimator {
 public:
  void add(const PairRatios& z);
  void merge(const PhaseEstimator& other);
  void reset();
  int frames() const { return frames_; }
  // phi_ij in (prior - pi/2, prior + pi/2]; the prior where no frame was added.
  Eigen::Matrix3d estimate(const Eigen::Matrix3d& prior_rad) const;

 private:
  PairRatios sum_squares_{};
  int frames_ = 0;
};

}  // namespace metrack
