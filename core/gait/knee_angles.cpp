#include "core/gait/knee_angles.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "core/error.h"
#include "core/estimator/pose_smoother.h"
#include "core/units.h"

namespace metrack::gait {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The right leg's JCS angles are the Cardan angles' signs; the left leg is
// its mirror image in the sagittal plane, so ab/adduction and axial rotation
// change sign (flexion does not).
double side_sign(Leg leg) {
  return leg == Leg::kRight ? 1.0 : -1.0;
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

// Rotation vector (axis times angle, rad) of a rotation matrix.
Eigen::Vector3d log_of(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

bool finite_rotation(const double* m) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(m[i])) return false;
  return true;
}

std::size_t index_at(const std::vector<double>& time_s, double t) {
  return static_cast<std::size_t>(std::lower_bound(time_s.begin(), time_s.end(), t) -
                                  time_s.begin());
}

}  // namespace

KneeAnglesDeg jcs_knee_angles(const Eigen::Matrix3d& k, Leg leg) {
  // k = Ry(a) Rx(b) Rz(c): the first axis (y) is fixed in the thigh, the last
  // (z) in the shank, the middle one (x turned by a) is perpendicular to both,
  // the floating axis: Grood & Suntay's JCS. Then
  //   k(1,2) = -sin b, k(0,2) = sin a cos b, k(2,2) = cos a cos b,
  //   k(1,0) = cos b sin c, k(1,1) = cos b cos c.
  const double a = std::atan2(k(0, 2), k(2, 2));
  const double b = std::asin(std::clamp(-k(1, 2), -1.0, 1.0));
  const double c = std::atan2(k(1, 0), k(1, 1));
  const double s = side_sign(leg);
  return {rad_to_deg(a), s * rad_to_deg(b), s * rad_to_deg(c)};
}

Eigen::Matrix3d knee_rotation_of(const KneeAnglesDeg& angles, Leg leg) {
  const double s = side_sign(leg);
  return (Eigen::AngleAxisd(deg_to_rad(angles.flexion), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(deg_to_rad(s * angles.adduction), Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(deg_to_rad(s * angles.internal_rotation), Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Eigen::Matrix3d mean_rotation(const std::vector<Eigen::Matrix3d>& rotations) {
  if (rotations.empty()) throw Error("mean rotation of no rotations");
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& r : rotations) sum += r;
  Eigen::Matrix3d m = nearest_rotation(sum / static_cast<double>(rotations.size()));
  // The chordal mean is within a fraction of the spread of the geodesic one;
  // a few Gauss-Newton steps on the tangent space make it the Karcher mean.
  for (int it = 0; it < 5; ++it) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (const auto& r : rotations) step += log_of(m.transpose() * r);
    step /= static_cast<double>(rotations.size());
    if (step.norm() < 1e-12) break;
    m = m * Eigen::AngleAxisd(step.norm(), step.normalized()).toRotationMatrix();
  }
  return m;
}

double rotation_angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return rad_to_deg(Eigen::AngleAxisd(a.transpose() * b).angle());
}

Eigen::Matrix3d knee_rotation(const Eigen::Matrix3d& q, const Eigen::Matrix3d& q0,
                              const Eigen::Matrix3d& thigh_axes) {
  return thigh_axes.transpose() * q * q0.transpose() * thigh_axes;
}

Eigen::Matrix3d shank_in_thigh(const double* m, bool actuator_on_thigh) {
  // Stored: M = R_act^T R_sen (the sensor's axes in actuator coordinates).
  // Wanted: Q = R_thigh^T R_shank.
  Eigen::Matrix3d r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return actuator_on_thigh ? r : Eigen::Matrix3d(r.transpose());
}

std::vector<double> smoothed_rotations(const std::vector<double>& pose_rotation,
                                       double frame_rate_hz) {
  const std::size_t frames = pose_rotation.size() / 9;
  std::vector<estimator::PoseSample> in(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    const double* m = pose_rotation.data() + 9 * f;
    if (!finite_rotation(m)) continue;
    in[f].valid = true;
    in[f].rotation << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  }
  estimator::PoseSmootherOptions o;
  o.frame_rate_hz = frame_rate_hz;
  const std::vector<estimator::PoseSample> out = estimator::smooth_poses(in, o);
  std::vector<double> r(pose_rotation.size(), kNaN);
  for (std::size_t f = 0; f < frames; ++f) {
    if (!out[f].valid) continue;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r[9 * f + 3 * i + j] = out[f].rotation(i, j);
  }
  return r;
}

AngleStrides summarize_angle(const std::vector<double>& time_s, const std::vector<double>& y,
                             const std::vector<Stride>& strides) {
  AngleStrides out;
  std::vector<double> mins, maxs, ranges;
  std::vector<std::vector<double>> curves;
  for (const Stride& s : strides) {
    const std::size_t a = index_at(time_s, s.start_s), b = index_at(time_s, s.end_s);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    bool valid = b > a && b <= y.size();
    for (std::size_t i = a; i < b && valid; ++i) {
      valid = std::isfinite(y[i]);
      lo = std::min(lo, y[i]);
      hi = std::max(hi, y[i]);
    }
    std::vector<double> curve = valid ? normalized_stride(time_s, y, s) : std::vector<double>{};
    if (curve.empty()) {
      ++out.strides_with_gaps;
      out.min_deg.push_back(kNaN);
      out.max_deg.push_back(kNaN);
      out.range_deg.push_back(kNaN);
      continue;
    }
    out.min_deg.push_back(lo);
    out.max_deg.push_back(hi);
    out.range_deg.push_back(hi - lo);
    mins.push_back(lo);
    maxs.push_back(hi);
    ranges.push_back(hi - lo);
    curves.push_back(std::move(curve));
  }
  out.min = stats_of(mins);
  out.max = stats_of(maxs);
  out.range = stats_of(ranges);
  out.curve_mean_deg.assign(kCurvePoints, kNaN);
  out.curve_sd_deg.assign(kCurvePoints, kNaN);
  for (int k = 0; k < kCurvePoints && !curves.empty(); ++k) {
    std::vector<double> at;
    for (const auto& c : curves) at.push_back(c[static_cast<std::size_t>(k)]);
    const Stats st = stats_of(at);
    out.curve_mean_deg[static_cast<std::size_t>(k)] = st.mean;
    out.curve_sd_deg[static_cast<std::size_t>(k)] = st.sd;
  }
  return out;
}

void knee_angles_per_frame(LegKneeAngles& out, const std::vector<double>& pose_rotation,
                           bool actuator_on_thigh, const Eigen::Matrix3d& thigh_axes) {
  const std::size_t frames = pose_rotation.size() / 9;
  out.flexion_deg.assign(frames, kNaN);
  out.adduction_deg.assign(frames, kNaN);
  out.internal_rotation_deg.assign(frames, kNaN);
  if (out.neutral_frames == 0) return;  // no neutral orientation: no angles
  for (std::size_t f = 0; f < frames; ++f) {
    const double* m = pose_rotation.data() + 9 * f;
    if (!finite_rotation(m)) continue;
    const KneeAnglesDeg a = jcs_knee_angles(
        knee_rotation(shank_in_thigh(m, actuator_on_thigh), out.neutral, thigh_axes), out.leg);
    out.flexion_deg[f] = a.flexion;
    out.adduction_deg[f] = a.adduction;
    out.internal_rotation_deg[f] = a.internal_rotation;
  }
}

void neutral_from_static(LegKneeAngles& out, const std::vector<double>& pose_rotation,
                         bool actuator_on_thigh) {
  std::vector<Eigen::Matrix3d> rs;
  for (std::size_t f = 0; f + 9 <= pose_rotation.size(); f += 9)
    if (finite_rotation(pose_rotation.data() + f))
      rs.push_back(shank_in_thigh(pose_rotation.data() + f, actuator_on_thigh));
  if (rs.empty())
    throw Error(std::string("static trial: the ") + to_string(out.leg) +
                " knee pair has no frame with a valid pose rotation");
  out.neutral = mean_rotation(rs);
  double ss = 0.0;
  for (const auto& r : rs) {
    const double d = rotation_angle_deg(out.neutral, r);
    ss += d * d;
  }
  out.neutral_spread_deg = std::sqrt(ss / static_cast<double>(rs.size()));
  out.neutral_frames = static_cast<int>(rs.size());
}

}  // namespace metrack::gait
