#include "core/estimator/pose_fit.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "core/dsp/sensor_model.h"
#include "core/pipeline.h"
#include "core/pose_bound.h"

namespace metrack::estimator {

Eigen::Matrix3d projected_field(const PairRatios& z, const Eigen::Matrix3d& scale,
                                const PairRatios& unit_rotation) {
  Eigen::Matrix3d y;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) y(i, j) = (at(z, i, j) * at(unit_rotation, i, j)).real() * scale(i, j);
  return y;
}

Eigen::Matrix3d entry_noise_shape(const Rig& rig, int actuator, int sensor,
                                  const std::vector<double>& probes_hz, double thermal_share) {
  const Eigen::Matrix3d scale = pair_scale(rig, actuator, sensor);
  Eigen::Matrix3d shape;
  for (int i = 0; i < 3; ++i) {
    const auto response =
        dsp::SensorResponse::of(rig.sensors.at(sensor).elements.at(i), rig.sample_rate_hz);
    const auto n = [&](double f) {
      const double h = dsp::sensor_model_magnitude(response, f);
      return thermal_share + (1.0 - thermal_share) / (h * h);
    };
    double probe = 0.0;
    for (double f : probes_hz) probe += n(f);
    probe = probes_hz.empty() ? 1.0 : probe / static_cast<double>(probes_hz.size());
    for (int j = 0; j < 3; ++j)
      shape(i, j) = 0.5 * scale(i, j) * scale(i, j) *
                    n(rig.actuators.at(actuator).coils.at(j).frequency_hz) / probe;
  }
  return shape;
}

namespace {

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& d) {
  const double angle = d.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, d / angle).toRotationMatrix();
}

struct Cost {
  double chi2 = 0.0;
  Eigen::Matrix<double, 9, 1> residual;  // weighted
};

Cost cost(const Eigen::Matrix3d& y, const Eigen::Matrix3d& w, const Eigen::Vector3d& p,
          const Eigen::Matrix3d& rotation) {
  const Eigen::Matrix3d f = dipole_field_matrix(p, rotation.transpose());
  Cost c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.residual(3 * i + j) = (y(i, j) - f(i, j)) * w(i, j);
  c.chi2 = c.residual.squaredNorm();
  return c;
}

}  // namespace

PoseFitResult fit_pose(const Eigen::Matrix3d& field, const Eigen::Matrix3d& sigma,
                       const PoseFitOptions& options) {
  PoseFitResult out;
  const RelativePose start = pose_from_field(field);
  out.pose = start;
  out.pose.rotation_valid = false;
  if (!(start.distance_m > 0.0) || !std::isfinite(start.distance_m)) return out;
  // Weights 1/sigma, scaled so that the largest is 1 (the scale changes nothing but
  // keeps the damping's numbers tame).
  Eigen::Matrix3d w = Eigen::Matrix3d::Ones();
  if ((sigma.array() > 0.0).all() && sigma.allFinite()) w = sigma.minCoeff() * sigma.cwiseInverse();
  Eigen::Vector3d p = start.distance_m * start.direction;
  Eigen::Matrix3d rotation = start.rotation;
  Cost now = cost(field, w, p, rotation);
  double lambda = 1e-3;
  for (int it = 0; it < options.max_iterations; ++it) {
    out.iterations = it + 1;
    PoseJacobian jac = pose_field_jacobian(p, rotation);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) jac.row(3 * i + j) *= w(i, j);
    const PoseMatrix6 jtj = jac.transpose() * jac;
    const Eigen::Matrix<double, 6, 1> g = jac.transpose() * now.residual;
    bool accepted = false;
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      PoseMatrix6 a = jtj;
      a.diagonal() += lambda * jtj.diagonal();
      const Eigen::Matrix<double, 6, 1> step = a.ldlt().solve(g);
      if (!step.allFinite()) break;
      const Eigen::Matrix3d r_try = exp_so3(step.head<3>()) * rotation;
      const Eigen::Vector3d p_try = p + step.tail<3>();
      const Cost c = cost(field, w, p_try, r_try);
      if (c.chi2 <= now.chi2) {
        const bool tiny = step.head<3>().norm() < 1e-10 && step.tail<3>().norm() < 1e-10 * p.norm();
        rotation = r_try;
        p = p_try;
        now = c;
        lambda = std::max(lambda / 10.0, 1e-9);
        accepted = true;
        if (tiny) out.converged = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!accepted) out.converged = true;  // no step lowers the cost: a minimum
    if (out.converged) break;
  }
  // Re-orthonormalize (exp steps keep R a rotation up to round-off).
  const Eigen::Quaterniond q(rotation);
  rotation = q.normalized().toRotationMatrix();
  const Eigen::Matrix3d f = dipole_field_matrix(p, rotation.transpose());
  out.offset_m = p;
  out.chi2 = now.chi2;
  const double norm = field.norm();
  out.relative_residual = norm > 0.0 ? (field - f).norm() / norm : 0.0;
  RelativePose& pose = out.pose;
  pose.distance_m = p.norm();
  Eigen::Vector3d e = p / pose.distance_m;
  Eigen::Index largest = 0;
  e.cwiseAbs().maxCoeff(&largest);
  if (e(largest) < 0.0) e = -e;
  pose.direction = e;
  pose.rotation = rotation;
  pose.orthogonality_error = start.orthogonality_error;
  // Validity is the fit's residual (a fit that ran out of iterations near its minimum is
  // still a good pose).
  pose.rotation_valid = std::isfinite(out.relative_residual) &&
                        out.relative_residual <= options.max_relative_residual;
  return out;
}

}  // namespace metrack::estimator
