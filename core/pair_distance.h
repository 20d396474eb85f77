#pragma once
// A pair's distance from one frame's ratios z = X/I (docs/dev/architecture.md#distance), as
// FramePipeline::evaluate computes it, for the paths that re-evaluate stored
// or smoothed ratios (process --estimator precise, calibrate's evaluation).
#include "core/distance.h"
#include "core/field.h"

namespace metrack {

// With a calibration (`weights` not null): its weights on the signed field,
// the ratios rotated by exp(-j phi) (`rotation`, phase_rotation of its
// phases). Without: the sign-free norm, and `rotation` is not used.
inline double pair_distance(const PairRatios& z, const Eigen::Matrix3d& scale,
                            const PairRatios& rotation, const PairWeights* weights) {
  return weights ? calibrated_distance(signed_field_rotated(z, scale, rotation).theta, *weights)
                 : distance_from_norm(field_norm_unsigned(z, scale));
}

}  // namespace metrack
