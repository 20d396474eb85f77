#pragma once
// Knee angles by a joint coordinate system (docs/dev/knee-angles.md). Core: no Qt, no file I/O.
//
// A knee pair measures the relative rotation of its thigh node and its shank
// node. A static trial (the subject standing still) gives that rotation in the
// neutral posture; referred to it and expressed in the thigh's anatomical axes,
// the rotation of each frame is the knee's, decomposed as Grood & Suntay (1983):
// flexion about the thigh's medio-lateral axis, ab/adduction about the floating
// axis, internal/external rotation about the shank's long axis.
//
// Anatomical axes (both legs): x anterior, y to the subject's left, z superior.
// Signs: flexion positive; adduction (varus) positive; internal rotation
// positive. Body-worn nodes are mounted with their axes along the anatomical
// ones (docs/dev/knee-angles.md#node-axes), so the thigh node's axes default to
// the identity.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/gait/gait_analysis.h"

namespace metrack::gait {

struct KneeAnglesDeg {
  double flexion = 0.0;            // + flexion, - extension (hyperextension)
  double adduction = 0.0;          // + adduction (varus), - abduction (valgus)
  double internal_rotation = 0.0;  // + internal, - external rotation of the shank
};

// The JCS angles of the knee rotation `k` (the shank's anatomical axes as
// columns, in the thigh's anatomical coordinates): k = Ry(flex) Rx(b) Rz(c)
// with b = adduction on the right leg and -adduction on the left (and so c).
KneeAnglesDeg jcs_knee_angles(const Eigen::Matrix3d& k, Leg leg);
// The inverse: the knee rotation of given angles (tests, the simulator).
Eigen::Matrix3d knee_rotation_of(const KneeAnglesDeg& angles, Leg leg);

// The mean of rotations on SO(3): the chordal L2 mean (the arithmetic mean of
// the matrices projected onto the nearest rotation, Moakher 2002), refined by
// Karcher (geodesic) mean iterations. Throws metrack::Error when empty.
Eigen::Matrix3d mean_rotation(const std::vector<Eigen::Matrix3d>& rotations);
// The geodesic angle between two rotations, degrees.
double rotation_angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// The knee rotation from a frame's relative rotation `q` and the static
// trial's mean `q0`, both the shank node's axes in thigh-node coordinates;
// `thigh_axes` has the thigh's anatomical axes as columns in node coordinates.
// K = U^T q q0^T U: the neutral posture is K = I.
Eigen::Matrix3d knee_rotation(const Eigen::Matrix3d& q, const Eigen::Matrix3d& q0,
                              const Eigen::Matrix3d& thigh_axes = Eigen::Matrix3d::Identity());

// A knee pair's stored pose rotation (row-major, the sensor's axes in actuator
// coordinates, docs/user/formats/session-format.md) as the shank node's axes in
// thigh-node coordinates. `actuator_on_thigh`: which node of the pair is on
// the thigh (knee_pairs.h knee_segments).
Eigen::Matrix3d shank_in_thigh(const double* pose_rotation_row_major, bool actuator_on_thigh);

// One angle over one leg's strides, as PairStrides for a distance.
struct AngleStrides {
  std::vector<double> min_deg, max_deg, range_deg;  // per used stride, NaN at a gap
  Stats min, max, range;                            // degrees, over strides without gaps
  int strides_with_gaps = 0;
  std::vector<double> curve_mean_deg, curve_sd_deg;  // kCurvePoints each, NaN if no stride
};
AngleStrides summarize_angle(const std::vector<double>& time_s,
                             const std::vector<double>& angle_deg,
                             const std::vector<Stride>& strides);

struct LegKneeAngles {
  Leg leg = Leg::kLeft;
  // The static trial's neutral relative orientation (shank node in thigh-node
  // coordinates) and the RMS geodesic spread of its frames about it (degrees):
  // a subject who moved during the static trial shows here.
  Eigen::Matrix3d neutral = Eigen::Matrix3d::Identity();
  double neutral_spread_deg = 0.0;
  int neutral_frames = 0;
  // Per analysed frame (KneeAngleReport::time_s), NaN where the pose is n/a.
  std::vector<double> flexion_deg, adduction_deg, internal_rotation_deg;
  AngleStrides flexion, adduction, internal_rotation;  // over the leg's used strides
};

struct KneeAngleReport {
  std::vector<double> time_s;         // the analysed frames
  std::array<LegKneeAngles, 2> legs;  // index(Leg)
  const LegKneeAngles& leg(Leg l) const { return legs[static_cast<std::size_t>(index(l))]; }
};

// A knee pair's rotation series ([frame*9 + 3*row + col], NaN = n/a) smoothed
// zero-phase on SO(3) by the pose smoother (core/estimator/pose_smoother.h,
// 6 Hz: gait's knee motion lies below it), at `frame_rate_hz`. The per-frame
// pose noise (a few degrees on noise-only hardware) would otherwise widen
// every stride's range of motion: its max - min picks the noise's extremes.
std::vector<double> smoothed_rotations(const std::vector<double>& pose_rotation,
                                       double frame_rate_hz);

// Per-frame angles of one leg from its knee pair's stored rotations
// ([frame*9 + 3*row + col], NaN = n/a) and the neutral orientation; all NaN
// when out.neutral_frames is 0 (no static trial frame to refer to).
void knee_angles_per_frame(LegKneeAngles& out, const std::vector<double>& pose_rotation,
                           bool actuator_on_thigh,
                           const Eigen::Matrix3d& thigh_axes = Eigen::Matrix3d::Identity());

// The neutral orientation of a static trial's frames of one knee pair: the
// mean rotation of its valid frames. Throws metrack::Error when none is valid.
void neutral_from_static(LegKneeAngles& out, const std::vector<double>& pose_rotation,
                         bool actuator_on_thigh);

}  // namespace metrack::gait
