#pragma once
// Pose TSV (docs/user/formats/formats.md, "Pose table"): the full relative pose of every
// pair per estimate, where the element phases are absolute (from the rig's
// carrier_phase_deg: characterized sensors). Header `time_s`, then per pair P
// (rig order): P_x P_y P_z (m: the sensor node's centre in the actuator's
// frame, hemisphere +x), P_qw P_qx P_qy P_qz (the sensor node's orientation in
// the actuator's frame: the rotation whose columns are the sensor's axes in
// actuator coordinates), P_err (how far the measured field matrix is from a
// rotation, 0 for an ideal dipole). `n/a` where the pair has no pose.
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/pose.h"

namespace metrack::io {

class PoseWriter {
 public:
  PoseWriter(const std::string& path, const std::vector<std::string>& pairs,
             Eigen::Vector3d hemisphere = Eigen::Vector3d::UnitX());
  // poses[p] is used where valid[p].
  void write(double time_s, const std::vector<const RelativePose*>& poses);
  void close();

 private:
  std::string path_;
  std::ofstream out_;
  std::size_t pairs_;
  Eigen::Vector3d hemisphere_;
};

}  // namespace metrack::io
