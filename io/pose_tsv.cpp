#include "io/pose_tsv.h"

#include <Eigen/Geometry>

#include "core/error.h"
#include "io/tsv.h"

namespace metrack::io {

PoseWriter::PoseWriter(const std::string& path, const std::vector<std::string>& pairs,
                       Eigen::Vector3d hemisphere)
    : path_(path), out_(path), pairs_(pairs.size()), hemisphere_(hemisphere) {
  if (!out_) throw Error(path + ": cannot write the pose table");
  out_ << "time_s";
  for (const auto& p : pairs)
    for (const char* c : {"_x", "_y", "_z", "_qw", "_qx", "_qy", "_qz", "_err"})
      out_ << '\t' << p << c;
  out_ << '\n';
}

void PoseWriter::write(double time_s, const std::vector<const RelativePose*>& poses) {
  out_ << tsv::format_value(time_s, 6);
  for (std::size_t p = 0; p < pairs_; ++p) {
    const RelativePose* pose = p < poses.size() ? poses[p] : nullptr;
    if (!pose) {
      for (int k = 0; k < 8; ++k) out_ << "\tn/a";
      continue;
    }
    const Eigen::Vector3d pos = hemisphere_position(*pose, hemisphere_);
    // RelativePose::rotation maps actuator-frame vectors to sensor components;
    // the sensor's orientation in the actuator frame is its transpose.
    Eigen::Quaterniond q(Eigen::Matrix3d(pose->rotation.transpose()));
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // one of the two equal quaternions: w >= 0
    for (int k = 0; k < 3; ++k) out_ << '\t' << tsv::format_value(pos(k), 7);
    out_ << '\t' << tsv::format_value(q.w(), 7) << '\t' << tsv::format_value(q.x(), 7) << '\t'
         << tsv::format_value(q.y(), 7) << '\t' << tsv::format_value(q.z(), 7);
    out_ << '\t' << tsv::format_value(pose->orthogonality_error, 6);
  }
  out_ << '\n';
}

void PoseWriter::close() {
  out_.close();
  if (!out_) throw Error(path_ + ": write failed (disk full?)");
}

}  // namespace metrack::io
