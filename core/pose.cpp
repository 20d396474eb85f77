#include "core/pose.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "core/distance.h"

namespace metrack {

namespace {
constexpr double kMaxOrthogonalityError = 0.2;
}

RelativePose pose_from_field(const Eigen::Matrix3d& theta) {
  RelativePose p;
  p.distance_m = distance_from_field(theta);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(theta.transpose() * theta);
  Eigen::Vector3d e = eig.eigenvectors().col(2);  // eigenvalues ascending
  Eigen::Index largest = 0;
  e.cwiseAbs().maxCoeff(&largest);
  if (e(largest) < 0.0) e = -e;
  p.direction = e;
  const double r3 = p.distance_m * p.distance_m * p.distance_m;
  const Eigen::Matrix3d raw =
      r3 * theta * (3.0 * e * e.transpose() - 2.0 * Eigen::Matrix3d::Identity());
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(raw, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  const double det = (u * v.transpose()).determinant();
  if (det < 0.0) u.col(2) = -u.col(2);
  p.rotation = u * v.transpose();
  p.orthogonality_error = (raw - p.rotation).norm();
  p.rotation_valid = raw.determinant() > 0.0 && p.orthogonality_error < kMaxOrthogonalityError;
  return p;
}

Eigen::Vector3d hemisphere_position(const RelativePose& pose, const Eigen::Vector3d& hemisphere) {
  const double sign = pose.direction.dot(hemisphere) < 0.0 ? -1.0 : 1.0;
  return sign * pose.distance_m * pose.direction;
}

Eigen::Vector3d azimuth_elevation_roll_deg(const Eigen::Matrix3d& m) {
  // m = Rz(a) Ry(e) Rx(r): m(2,0) = -sin e, m(1,0)/m(0,0) = tan a, m(2,1)/m(2,2) = tan r.
  const double e = std::asin(std::clamp(-m(2, 0), -1.0, 1.0));
  double a = 0.0, r = 0.0;
  if (std::abs(m(2, 0)) < 1.0 - 1e-12) {
    a = std::atan2(m(1, 0), m(0, 0));
    r = std::atan2(m(2, 1), m(2, 2));
  } else {  // gimbal lock: only a - r (or a + r) is defined; put it all in the azimuth
    a = std::atan2(-m(0, 1), m(1, 1));
  }
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  return {a * kDeg, e * kDeg, r * kDeg};
}

Eigen::Matrix3d dipole_field_matrix(const Eigen::Vector3d& offset_m, const Eigen::Matrix3d& r_rel) {
  const double r = offset_m.norm();
  const Eigen::Vector3d e = offset_m / r;
  const Eigen::Matrix3d phi = 0.5 * (3.0 * e * e.transpose() - Eigen::Matrix3d::Identity());
  return r_rel.transpose() * phi / (r * r * r);
}

}  // namespace metrack
