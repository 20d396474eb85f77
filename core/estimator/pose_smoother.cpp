#include "core/estimator/pose_smoother.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/estimator/field_smoother.h"

namespace metrack::estimator {

namespace {

Eigen::Vector3d log_so3(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& d) {
  const double angle = d.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, d / angle).toRotationMatrix();
}

}  // namespace

std::vector<PoseSample> smooth_poses(const std::vector<PoseSample>& in,
                                     const PoseSmootherOptions& o) {
  const std::vector<double> taps =
      lowpass_taps(o.cutoff_hz, o.frame_rate_hz, o.half_taps, o.kaiser_beta);
  const auto n = static_cast<std::int64_t>(in.size());
  const int h = o.half_taps;
  std::vector<PoseSample> out(in.size());
  // Outliers: valid frames far from both their nearest valid neighbours.
  std::vector<std::uint8_t> use(in.size(), 0);
  {
    std::int64_t prev = -1;
    for (std::int64_t k = 0; k < n; ++k) {
      if (!in[static_cast<std::size_t>(k)].valid) continue;
      std::int64_t next = k + 1;
      while (next < n && !in[static_cast<std::size_t>(next)].valid) ++next;
      const auto far = [&](std::int64_t m) {
        return m < 0 || m >= n ||
               log_so3(in[static_cast<std::size_t>(m)].rotation *
                       in[static_cast<std::size_t>(k)].rotation.transpose())
                       .norm() > o.max_jump_rad;
      };
      const bool alone = prev < 0 && next >= n;
      use[static_cast<std::size_t>(k)] = alone || !(far(prev) && far(next)) ? 1 : 0;
      prev = k;
    }
  }
  for (std::int64_t k = 0; k < n; ++k) {
    const PoseSample& own = in[static_cast<std::size_t>(k)];
    PoseSample& res = out[static_cast<std::size_t>(k)];
    if (!own.valid) continue;
    const std::int64_t lo = std::max<std::int64_t>(0, k - h), hi = std::min<std::int64_t>(n - 1, k + h);
    Eigen::Matrix3d ref = own.rotation;
    for (int pass = 0; pass < 2; ++pass) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double weight = 0.0;
      for (std::int64_t m = lo; m <= hi; ++m) {
        const PoseSample& q = in[static_cast<std::size_t>(m)];
        if (!q.valid || (!use[static_cast<std::size_t>(m)] && m != k)) continue;
        const Eigen::Vector3d d = log_so3(q.rotation * ref.transpose());
        const double w = taps[static_cast<std::size_t>(m - k + h)];
        sum += w * d;
        weight += w;
      }
      if (weight > 0.0) ref = exp_so3(sum / weight) * ref;
    }
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    double weight = 0.0;
    for (std::int64_t m = lo; m <= hi; ++m) {
      const PoseSample& q = in[static_cast<std::size_t>(m)];
      if (!q.valid || (!use[static_cast<std::size_t>(m)] && m != k)) continue;
      const double w = taps[static_cast<std::size_t>(m - k + h)];
      p += w * (q.offset_m.dot(own.offset_m) < 0.0 ? -q.offset_m : q.offset_m);
      weight += w;
    }
    res.valid = true;
    res.rotation = ref;
    res.offset_m = weight > 0.0 ? Eigen::Vector3d(p / weight) : own.offset_m;
  }
  return out;
}

}  // namespace metrack::estimator
