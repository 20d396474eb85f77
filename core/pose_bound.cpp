#include "core/pose_bound.h"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "core/pose.h"

namespace metrack {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// chi distribution with 3 degrees of freedom: P(|z| <= r), z ~ N(0, I3).
double chi3_cdf(double r) {
  if (r <= 0.0) return 0.0;
  return std::erf(r / std::numbers::sqrt2) -
         std::sqrt(2.0 / std::numbers::pi) * r * std::exp(-0.5 * r * r);
}

}  // namespace

PoseJacobian pose_field_jacobian(const Eigen::Vector3d& p, const Eigen::Matrix3d& rotation) {
  const double r2 = p.squaredNorm();
  const double r = std::sqrt(r2);
  const double r3 = r2 * r, r5 = r3 * r2, r7 = r5 * r2;
  // G(p) = (3 p p^T / r^5 - I / r^3) / 2.
  const Eigen::Matrix3d g = 0.5 * (3.0 * p * p.transpose() / r5 - Eigen::Matrix3d::Identity() / r3);
  const Eigen::Matrix3d rg = rotation * g;
  PoseJacobian jac;
  for (int k = 0; k < 3; ++k) {
    // R -> exp([d]x) R: dF/dd_k = [e_k]x R G.
    const Eigen::Matrix3d d_rot = skew(Eigen::Vector3d::Unit(k)) * rg;
    const Eigen::Vector3d ek = Eigen::Vector3d::Unit(k);
    const Eigen::Matrix3d dg =
        0.5 * (3.0 * (ek * p.transpose() + p * ek.transpose()) / r5 -
               15.0 * p(k) * p * p.transpose() / r7 + 3.0 * p(k) * Eigen::Matrix3d::Identity() / r5);
    const Eigen::Matrix3d d_pos = rotation * dg;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        jac(3 * i + j, k) = d_rot(i, j);
        jac(3 * i + j, 3 + k) = d_pos(i, j);
      }
  }
  return jac;
}

PoseMatrix6 pose_fisher_information(const Eigen::Vector3d& offset_m,
                                    const Eigen::Matrix3d& rotation,
                                    const Eigen::Matrix3d& sigma_field) {
  const PoseJacobian jac = pose_field_jacobian(offset_m, rotation);
  PoseMatrix6 info = PoseMatrix6::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double s = sigma_field(i, j);
      if (!(s > 0.0) || !std::isfinite(s)) continue;  // an entry that informs nothing
      const Eigen::Matrix<double, 1, 6> row = jac.row(3 * i + j);
      info.noalias() += row.transpose() * row / (s * s);
    }
  return info;
}

double gaussian_norm_median(const Eigen::Matrix3d& c) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);
  const Eigen::Vector3d sd = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  if (sd.maxCoeff() <= 0.0) return 0.0;
  // x = A z with A = diag(sd) in the eigenbasis; |x| <= s  <=>  |z| <= s / |A u| along
  // the unit direction u of z: P(|x| <= s) = mean over the sphere of chi3_cdf(s / |A u|).
  // Gauss-Legendre in cos(theta) (the integrand is smooth) times the trapezoid in phi.
  static constexpr int kNodes = 16;
  static const auto legendre = [] {
    std::array<std::pair<double, double>, kNodes> nodes{};
    for (int i = 0; i < kNodes; ++i) {
      double x = std::cos(std::numbers::pi * (i + 0.75) / (kNodes + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = x;
        for (int k = 2; k <= kNodes; ++k) {
          const double pk = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = pk;
        }
        dp = kNodes * (x * p1 - p0) / (x * x - 1.0);
        const double dx = p1 / dp;
        x -= dx;
        if (std::abs(dx) < 1e-15) break;
      }
      nodes[static_cast<std::size_t>(i)] = {x, 2.0 / ((1.0 - x * x) * dp * dp)};
    }
    return nodes;
  }();
  constexpr int kPhi = 32;
  const auto cdf = [&](double s) {
    double sum = 0.0;
    for (const auto& [ct, w] : legendre) {
      const double st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
      for (int k = 0; k < kPhi; ++k) {
        const double ph = 2.0 * std::numbers::pi * k / kPhi;
        const Eigen::Vector3d u(st * std::cos(ph), st * std::sin(ph), ct);
        sum += w * chi3_cdf(s / sd.cwiseProduct(u).norm());
      }
    }
    return sum / (2.0 * kPhi);
  };
  double lo = 0.0, hi = 3.0 * sd.norm();
  for (int it = 0; it < 40; ++it) {  // 3 sd / 2^40: round-off
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) < 0.5 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

void fill_figures(PoseBound& b, const Eigen::Vector3d& offset_m) {
  const Eigen::Matrix3d c_rot = b.covariance.topLeftCorner<3, 3>();
  const Eigen::Matrix3d c_pos = b.covariance.bottomRightCorner<3, 3>();
  b.orientation_rms_rad = std::sqrt(std::max(0.0, c_rot.trace()));
  b.position_rms_m = std::sqrt(std::max(0.0, c_pos.trace()));
  b.orientation_median_rad = gaussian_norm_median(c_rot);
  b.position_median_m = gaussian_norm_median(c_pos);
  const Eigen::Vector3d e = offset_m.normalized();
  b.distance_sd_m = std::sqrt(std::max(0.0, e.dot(c_pos * e)));
}

}  // namespace

PoseBound pose_bound(const Eigen::Vector3d& offset_m, const Eigen::Matrix3d& rotation,
                     const Eigen::Matrix3d& sigma_field) {
  PoseBound b;
  const PoseMatrix6 info = pose_fisher_information(offset_m, rotation, sigma_field);
  const Eigen::LDLT<PoseMatrix6> ldlt(info);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return b;
  // Singular (fewer than six informative entries): LDLT succeeds with a zero pivot.
  if (ldlt.vectorD().minCoeff() <= 1e-14 * ldlt.vectorD().maxCoeff()) return b;
  b.covariance = ldlt.solve(PoseMatrix6::Identity());
  b.covariance = 0.5 * (b.covariance + b.covariance.transpose()).eval();
  b.valid = true;
  fill_figures(b, offset_m);
  return b;
}

PoseQuality pose_quality(const Eigen::Matrix3d& field, const Eigen::Matrix3d& sigma_field,
                         const Eigen::Vector3d& offset_m, const Eigen::Matrix3d& rotation) {
  PoseQuality q;
  if (!((sigma_field.array() > 0.0).all() && sigma_field.allFinite()) || !(offset_m.norm() > 0.0))
    return q;
  const PoseMatrix6 info = pose_fisher_information(offset_m, rotation, sigma_field);
  const Eigen::LDLT<PoseMatrix6> ldlt(info);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all()) return q;
  const PoseMatrix6 c = ldlt.solve(PoseMatrix6::Identity());
  const Eigen::Matrix3d model = dipole_field_matrix(offset_m, rotation.transpose());
  q.reduced_chi2 = (field - model).cwiseQuotient(sigma_field).squaredNorm() / 3.0;
  q.bound_angle_rad = std::sqrt(c.topLeftCorner<3, 3>().trace());
  q.bound_position_m = std::sqrt(c.bottomRightCorner<3, 3>().trace());
  const double k = std::sqrt(q.reduced_chi2);
  q.estimate_angle_rad = k * q.bound_angle_rad;
  q.estimate_position_m = k * q.bound_position_m;
  q.valid = std::isfinite(q.estimate_angle_rad) && std::isfinite(q.estimate_position_m);
  return q;
}

PoseBound scaled_bound(const PoseBound& in, double variance_factor) {
  PoseBound b = in;
  const double s = std::sqrt(variance_factor);
  b.covariance *= variance_factor;
  b.orientation_rms_rad *= s;
  b.orientation_median_rad *= s;
  b.position_rms_m *= s;
  b.position_median_m *= s;
  b.distance_sd_m *= s;
  return b;
}

double smoothing_variance_factor(const std::vector<double>& taps, int hop_samples,
                                 int window_samples) {
  const int n = static_cast<int>(taps.size());
  double v = 0.0;
  for (int k = 0; k < n; ++k)
    for (int l = 0; l < n; ++l) {
      const double rho = std::max(0.0, 1.0 - std::abs(k - l) * static_cast<double>(hop_samples) /
                                                 window_samples);
      v += taps[static_cast<std::size_t>(k)] * taps[static_cast<std::size_t>(l)] * rho;
    }
  return v;
}

double ideal_lowpass_variance_factor(double bandwidth_hz, double window_s) {
  // T * int_{-B}^{B} sinc^2(f T) df = (2 / pi) * int_0^{pi B T} sin^2(x) / x^2 dx (Simpson).
  const double top = std::numbers::pi * bandwidth_hz * window_s;
  if (top <= 0.0) return 0.0;
  const int n = 2000;
  const double h = top / n;
  const auto f = [](double x) { return x == 0.0 ? 1.0 : std::pow(std::sin(x) / x, 2); };
  double s = f(0.0) + f(top);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(i * h);
  return 2.0 / std::numbers::pi * s * h / 3.0;
}

}  // namespace metrack
