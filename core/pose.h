#pragma once
// Relative pose of a pair from its signed field matrix (docs/dev/architecture.md#pose).
// With the paper's eq. 4, Theta = (1/r^3) R Phi(e), where R maps actuator-frame
// vectors to sensor-frame components (R = R_rel^T, R_rel's columns being the
// sensor's axes in the actuator frame):
//   M = Theta^T Theta = (3 e e^T + I) / (4 r^6)  -> e = eigenvector of the largest
//   eigenvalue (up to sign), in the actuator frame;
//   R = r^3 Theta (3 e e^T - 2 I)   (Phi^-1 = 3 e e^T - 2 I), projected onto SO(3).
// Needs absolute signs: only meaningful where phi comes from characterization.
#include <Eigen/Core>

namespace metrack {

struct RelativePose {
  double distance_m = 0.0;
  Eigen::Vector3d direction =
      Eigen::Vector3d::UnitX();  // unit, sign canonical: largest |component| > 0
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // the paper's R, nearest proper rotation
  // || R_raw - rotation ||_F: 0 for an ideal dipole, grows with model error and
  // with sign errors (a flipped entry makes R_raw far from any rotation).
  double orthogonality_error = 0.0;
  bool rotation_valid = false;  // det(R_raw) > 0 and orthogonality_error small
};

RelativePose pose_from_field(const Eigen::Matrix3d& theta);

// The ideal field matrix of a pair: sensor at distance r in direction e (actuator
// frame), sensor orientation relative to the actuator R (columns = sensor axes in
// the actuator frame): Theta = R^T Phi(e) / r^3.
Eigen::Matrix3d dipole_field_matrix(const Eigen::Vector3d& offset_m, const Eigen::Matrix3d& r_rel);

}  // namespace metrack

namespace metrack {

// The sensor's position relative to the actuator, in the actuator frame:
// distance times direction. A dipole field is the same at e and -e, so the
// position is known only up to that sign; like magnetic trackers' "hemisphere"
// setting, the sign is the one with position . hemisphere >= 0 (default +x).
Eigen::Vector3d hemisphere_position(const RelativePose& pose,
                                    const Eigen::Vector3d& hemisphere = Eigen::Vector3d::UnitX());

}  // namespace metrack

namespace metrack {

// The sensor's orientation in the actuator frame as azimuth (about z), elevation
// (about the new y) and roll (about the new x), degrees: the Z-Y-X angles that
// magnetic trackers report. `sensor_axes` has the sensor's axes as columns, in
// actuator coordinates (RelativePose::rotation transposed).
Eigen::Vector3d azimuth_elevation_roll_deg(const Eigen::Matrix3d& sensor_axes);

}  // namespace metrack
