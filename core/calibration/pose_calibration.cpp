#include "core/calibration/pose_calibration.h"

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "core/error.h"
#include "core/pose.h"

namespace metrack::calibration {

Eigen::Matrix3d map_noise(const PoseMap& m, const Eigen::Matrix3d& sigma) {
  const Eigen::Matrix3d l2 = m.left.cwiseAbs2(), r2 = m.right.cwiseAbs2();
  return (l2 * sigma.cwiseAbs2() * r2).cwiseSqrt();
}

namespace {

struct Sample {
  Eigen::Matrix3d y, f;
  Eigen::Matrix3d w;  // 1 / sigma_ij^2
};

// sum w_ij (y - A F B)_ij^2 / (9 N)
double chi2_per_entry(const std::vector<Sample>& s, const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  double sum = 0.0;
  for (const auto& x : s) sum += (x.y - a * x.f * b).cwiseAbs2().cwiseProduct(x.w).sum();
  return sum / (9.0 * static_cast<double>(s.size()));
}

double relative_rms(const std::vector<Sample>& s, const PoseMap& m) {
  double sum = 0.0;
  for (const auto& x : s) sum += (apply(m, x.y) - x.f).squaredNorm() / x.f.squaredNorm();
  return std::sqrt(sum / static_cast<double>(s.size()));
}

Eigen::Matrix3d invert(const Eigen::Matrix3d& m, const char* side) {
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
  if (!lu.isInvertible())
    throw Error(std::string("pose calibration: the fitted ") + side + " matrix is singular");
  return lu.inverse();
}

}  // namespace

PoseMapFit fit_pose_map(std::span<const PoseTrainingSample> samples, const PoseMapOptions& options) {
  PoseMapFit out;
  std::vector<Sample> s;
  s.reserve(samples.size());
  for (const auto& t : samples) {
    const double r = t.true_offset_m.norm();
    if (!t.field.allFinite() || !t.true_offset_m.allFinite() || !t.true_rotation.allFinite() ||
        !(r > 0.0) || t.field.squaredNorm() == 0.0) {
      ++out.skipped;
      continue;
    }
    const Eigen::Matrix3d f = dipole_field_matrix(t.true_offset_m, t.true_rotation.transpose());
    Eigen::Matrix3d w = Eigen::Matrix3d::Constant(1.0 / f.squaredNorm());
    if ((t.sigma.array() > 0.0).all() && t.sigma.allFinite()) w = t.sigma.cwiseAbs2().cwiseInverse();
    s.push_back({t.field, f, w});
  }
  out.samples = s.size();
  if (s.size() < 9)
    throw Error("pose calibration: " + std::to_string(s.size()) +
                " usable samples with a reference pose (" + std::to_string(out.skipped) +
                " skipped); at least 9 are needed");
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity(), b = Eigen::Matrix3d::Identity();
  double now = chi2_per_entry(s, a, b);
  out.chi2_per_entry_before = now;
  out.relative_rms_before = relative_rms(s, PoseMap{});
  // Gauss-Newton on the 18 entries of A and B (the residual is bilinear in them), with the
  // prior: theta = [vec(A); vec(B)] row-major, r_ij = y_ij - (A F B)_ij,
  // dr_ij/dA_kl = -delta_ik (F B)_lj, dr_ij/dB_kl = -delta_lj (A F)_ik.
  const double total = 9.0 * static_cast<double>(s.size());
  const double prior = options.prior_sd > 0.0 ? 1.0 / (options.prior_sd * options.prior_sd) : 0.0;
  const auto penalized = [&](const Eigen::Matrix3d& a_, const Eigen::Matrix3d& b_) {
    const Eigen::Matrix3d i3 = Eigen::Matrix3d::Identity();
    return chi2_per_entry(s, a_, b_) * total + prior * ((a_ - i3).squaredNorm() + (b_ - i3).squaredNorm());
  };
  double cost_now = penalized(a, b);
  using Vector18 = Eigen::Matrix<double, 18, 1>;
  using Matrix18 = Eigen::Matrix<double, 18, 18>;
  for (int it = 0; it < options.max_iterations; ++it) {
    out.iterations = it + 1;
    Matrix18 n = Matrix18::Zero();
    Vector18 g = Vector18::Zero();
    for (const auto& x : s) {
      const Eigen::Matrix3d fb = x.f * b, af = a * x.f;
      const Eigen::Matrix3d r = x.y - af * b;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          Vector18 d = Vector18::Zero();  // d(A F B)_ij / d theta
          for (int l = 0; l < 3; ++l) d(3 * i + l) = fb(l, j);
          for (int k = 0; k < 3; ++k) d(9 + 3 * k + j) = af(i, k);
          n.noalias() += x.w(i, j) * d * d.transpose();
          g.noalias() += x.w(i, j) * r(i, j) * d;
        }
    }
    const Eigen::Matrix3d i3 = Eigen::Matrix3d::Identity();
    for (int k = 0; k < 9; ++k) {
      n(k, k) += prior;
      n(9 + k, 9 + k) += prior;
      g(k) -= prior * (a(k / 3, k % 3) - i3(k / 3, k % 3));
      g(9 + k) -= prior * (b(k / 3, k % 3) - i3(k / 3, k % 3));
    }
    const Eigen::JacobiSVD<Matrix18> svd(n, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto sv = svd.singularValues();
    // Without a prior the product's scale (A c, B / c) is free: that one direction is
    // dropped; any other near-null direction means the poses do not determine the map.
    Vector18 step = Vector18::Zero();
    int null_count = 0;
    for (int k = 0; k < 18; ++k) {
      if (!(sv(k) > 1e-10 * sv(0))) {
        ++null_count;
        continue;
      }
      step += svd.matrixV().col(k) * (svd.matrixU().col(k).dot(g) / sv(k));
    }
    if (null_count > 1)
      throw Error("pose calibration: the training poses do not determine the map (" +
                  std::to_string(null_count) + " free directions); record more varied poses");
    Eigen::Matrix3d a_try = a, b_try = b;
    for (int k = 0; k < 9; ++k) {
      a_try(k / 3, k % 3) += step(k);
      b_try(k / 3, k % 3) += step(9 + k);
    }
    double next = penalized(a_try, b_try);
    // The residual is bilinear, so a full step can overshoot far from the minimum: halve it.
    for (int h = 0; h < 20 && !(next <= cost_now); ++h) {
      step *= 0.5;
      a_try = a;
      b_try = b;
      for (int k = 0; k < 9; ++k) {
        a_try(k / 3, k % 3) += step(k);
        b_try(k / 3, k % 3) += step(9 + k);
      }
      next = penalized(a_try, b_try);
    }
    if (!(next <= cost_now)) break;  // no step lowers the cost: a minimum
    a = a_try;
    b = b_try;
    const bool done = cost_now - next <= options.tolerance * cost_now;
    cost_now = next;
    if (done) break;
  }
  if (prior == 0.0) {  // the free scale: |A|_F = |B|_F
    const double k = std::sqrt(a.norm() / b.norm());
    a /= k;
    b *= k;
  }
  now = chi2_per_entry(s, a, b);
  out.map.left = invert(a, "element-side");
  out.map.right = invert(b, "coil-side");
  out.chi2_per_entry_after = now;
  out.relative_rms_after = relative_rms(s, out.map);
  return out;
}

}  // namespace metrack::calibration
