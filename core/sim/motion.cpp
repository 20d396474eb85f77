#include "core/sim/motion.h"

#include <cmath>

#include "core/error.h"
#include "core/sim/random.h"
#include "core/units.h"

namespace metrack::sim {

Eigen::Matrix3d rotation_x(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d rotation_y(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Eigen::Matrix3d rotation_z(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

Scenario parse_scenario(const std::string& name) {
  if (name == "gait") return Scenario::kGait;
  if (name == "wand") return Scenario::kWand;
  if (name == "static") return Scenario::kStatic;
  if (name == "stand") return Scenario::kStand;
  throw Error("scenario \"" + name + "\": expected gait, wand, static or stand");
}

std::string to_string(Scenario s) {
  switch (s) {
    case Scenario::kGait: return "gait";
    case Scenario::kWand: return "wand";
    case Scenario::kStatic: return "static";
    case Scenario::kStand: return "stand";
  }
  return "?";
}

namespace {
Eigen::Matrix3d small_rotation(Rng& rng, double sigma_rad) {
  return rotation_z(rng.normal(0, sigma_rad)) * rotation_y(rng.normal(0, sigma_rad)) *
         rotation_x(rng.normal(0, sigma_rad));
}
// Periodic bump on the unit circle of stride phase, centred at c with width w.
double bump(double phase, double c, double w) {
  double d = phase - c;
  d -= std::round(d);
  return std::exp(-(d * d) / (w * w));
}
}  // namespace

Subject Subject::draw(std::uint64_t seed) {
  Rng rng = Rng(seed).fork(0x5bu);
  Subject s;
  const double size = rng.uniform(0.9, 1.1);
  s.thigh_length_m = 0.43 * size * rng.uniform(0.97, 1.03);
  s.shank_length_m = 0.43 * size * rng.uniform(0.97, 1.03);
  s.hip_width_m = 0.18 * size * rng.uniform(0.93, 1.07);
  s.hip_height_m = s.thigh_length_m + s.shank_length_m + 0.06 * size;
  s.thigh_sensor_fraction = rng.uniform(0.5, 0.7);
  s.shank_actuator_fraction = rng.uniform(0.25, 0.45);
  s.thigh_sensor_offset_m = rng.uniform(0.06, 0.09);
  s.shank_actuator_offset_m = rng.uniform(0.04, 0.06);
  for (auto& m : s.mount) m = small_rotation(rng, deg_to_rad(6.0));
  return s;
}

MotionModel::MotionModel(const MotionConfig& config)
    : config_(config), subject_(Subject::draw(config.seed)) {
  Rng rng = Rng(config.seed).fork(0x40u);
  const double v = config.speed_m_per_s;
  const double leg = subject_.thigh_length_m + subject_.shank_length_m;
  // Stride length grows with speed (about 1.1 m at 1 m/s for an 0.86 m leg).
  const double stride_m = leg * (0.85 + 0.45 * std::min(v, 1.6));
  stride_hz_ = v > 0 ? v / stride_m : 0.0;
  hip_amplitude_rad_ = deg_to_rad(10.0 + 10.0 * std::min(v, 1.4)) * rng.uniform(0.92, 1.08);
  hip_offset_rad_ = deg_to_rad(8.0) * rng.uniform(0.8, 1.2);
  knee_stance_rad_ = deg_to_rad(8.0 + 8.0 * std::min(v, 1.4));
  knee_swing_rad_ = deg_to_rad(45.0 + 15.0 * std::min(v, 1.4)) * rng.uniform(0.93, 1.07);
  for (double& p : phase_jitter_) p = rng.uniform(0.0, kTwoPi);
  for (double& p : wand_phases_) p = rng.uniform(0.0, kTwoPi);
  stand_right_ = {rng.uniform(0.0, 0.15), -0.36 - rng.uniform(0.0, 0.04), 0.50};
  stand_left_ = {rng.uniform(0.0, 0.15), 0.36 + rng.uniform(0.0, 0.04), 0.50};
  stand_mount_[0] = rotation_z(kPi / 2) * small_rotation(rng, deg_to_rad(4.0));
  stand_mount_[1] = rotation_z(-kPi / 2) * small_rotation(rng, deg_to_rad(4.0));
  wand_sensor_orientation_ = rotation_z(rng.uniform(0, kTwoPi)) *
                             rotation_y(rng.uniform(-1.0, 1.0)) *
                             rotation_x(rng.uniform(0, kTwoPi));
}

double MotionModel::stride_phase(double t, int leg) const {
  // Slow variability of cadence: the phase wanders by a few percent of a stride.
  const double wander = 0.04 * std::sin(kTwoPi * 0.031 * t + phase_jitter_[0]) +
                        0.02 * std::sin(kTwoPi * 0.077 * t + phase_jitter_[1]);
  const double phase = stride_hz_ * t + wander + (leg == 1 ? 0.5 : 0.0);
  return phase - std::floor(phase);
}

void MotionModel::poses(double t, std::vector<NodePose>& act, std::vector<NodePose>& sen) const {
  act.resize(2);
  sen.resize(4);
  switch (config_.scenario) {
    case Scenario::kGait: gait(t, act, sen); break;
    case Scenario::kStatic: gait(0.0, act, sen); break;
    case Scenario::kStand: gait(0.0, act, sen); break;
    case Scenario::kWand: wand(t, act, sen); break;
  }
}

double MotionModel::knee_flexion_rad(double t, int leg) const {
  if (config_.scenario == Scenario::kStand) return 0.0;
  const bool moving = config_.scenario == Scenario::kGait && stride_hz_ > 0;
  const double ph = stride_phase(moving ? t : 0.0, leg);
  return deg_to_rad(4.0) + knee_stance_rad_ * bump(ph, 0.13, 0.07) +
         knee_swing_rad_ * bump(ph, 0.72, 0.12);
}

void MotionModel::gait(double t, std::vector<NodePose>& act, std::vector<NodePose>& sen) const {
  const Subject& s = subject_;
  const bool moving = config_.scenario == Scenario::kGait && stride_hz_ > 0;
  const double tt = moving ? t : 0.0;
  const bool standing = config_.scenario == Scenario::kStand;
  // Pelvis: drift on the treadmill, vertical bounce at twice the stride rate,
  // lateral sway and yaw at the stride rate.
  const double phase_r = stride_phase(tt, 0);
  const double drift = moving ? 0.04 * std::sin(kTwoPi * 0.021 * t + phase_jitter_[2]) +
                                    0.02 * std::sin(kTwoPi * 0.053 * t + phase_jitter_[3])
                              : 0.0;
  const double bounce = moving ? 0.012 * std::cos(2.0 * kTwoPi * phase_r) : 0.0;
  const double sway = moving ? 0.015 * std::sin(kTwoPi * phase_r) : 0.0;
  const double yaw = moving ? deg_to_rad(4.0) * std::sin(kTwoPi * phase_r) : 0.0;
  const Eigen::Vector3d pelvis(drift, sway, s.hip_height_m + bounce);
  const Eigen::Matrix3d pelvis_rot = rotation_z(yaw);

  for (int leg = 0; leg < 2; ++leg) {  // 0 right, 1 left
    const double side = leg == 0 ? -1.0 : 1.0;
    const double ph = stride_phase(tt, leg);
    // Sagittal hip flexion (forward positive) and knee flexion over the stride,
    // heel strike at phase 0: a loading bump in stance and the swing peak.
    // Standing (a static trial): hip and knee straight, no abduction.
    const double hip = standing ? 0.0
                                : hip_offset_rad_ + hip_amplitude_rad_ * std::cos(kTwoPi * ph) +
                                      0.1 * hip_amplitude_rad_ * std::cos(2 * kTwoPi * ph + 0.6);
    const double knee = knee_flexion_rad(tt, leg);
    const double abduction =
        standing ? 0.0 : side * deg_to_rad(3.0) * std::sin(kTwoPi * ph + 0.3);
    const Eigen::Vector3d hip_pos = pelvis + pelvis_rot * Eigen::Vector3d(0, side * s.hip_width_m / 2, 0);
    // Rotating about -y moves the knee forward for positive flexion.
    const Eigen::Matrix3d thigh_rot = pelvis_rot * rotation_x(abduction) * rotation_y(-hip);
    const Eigen::Matrix3d shank_rot = thigh_rot * rotation_y(knee);
    const Eigen::Vector3d knee_pos = hip_pos + thigh_rot * Eigen::Vector3d(0, 0, -s.thigh_length_m);
    // Sensor on the thigh: S1 right, S0 left; actuator on the shank: A0 right, A1 left.
    const int sensor = leg == 0 ? 1 : 0;
    sen[sensor].position_m =
        hip_pos + thigh_rot * Eigen::Vector3d(0.02, side * s.thigh_sensor_offset_m,
                                              -s.thigh_sensor_fraction * s.thigh_length_m);
    sen[sensor].orientation = thigh_rot * s.mount[2 + sensor];
    act[leg].position_m =
        knee_pos + shank_rot * Eigen::Vector3d(0.02, side * s.shank_actuator_offset_m,
                                               -s.shank_actuator_fraction * s.shank_length_m);
    act[leg].orientation = shank_rot * s.mount[leg];
  }
  sen[2].position_m = stand_right_;
  sen[2].orientation = stand_mount_[0];
  sen[3].position_m = stand_left_;
  sen[3].orientation = stand_mount_[1];
}

void MotionModel::wand(double t, std::vector<NodePose>& act, std::vector<NodePose>& sen) const {
  // Every node but the wand pair is parked far away (> 1.5 m from everything).
  for (int a = 0; a < 2; ++a) {
    act[a].position_m = {3.0, 2.0 * a - 1.0, 0.2};
    act[a].orientation = Eigen::Matrix3d::Identity();
  }
  for (int s = 0; s < 4; ++s) {
    sen[s].position_m = {-3.0, 2.0 * s - 3.0, 0.2};
    sen[s].orientation = Eigen::Matrix3d::Identity();
  }
  const Eigen::Vector3d centre(0.0, 0.0, 1.0);
  auto& sensor = sen[config_.wand_sensor];
  sensor.position_m = centre;
  sensor.orientation = wand_sensor_orientation_;
  const double* p = wand_phases_;
  // Distance 10..60 cm, direction over the whole sphere, orientation over all
  // of SO(3): slow sums of incommensurate sines, as a hand would move.
  const double r = 0.35 + 0.19 * std::sin(kTwoPi * 0.063 * t + p[0]) +
                   0.06 * std::sin(kTwoPi * 0.17 * t + p[1]);
  const double azimuth = kTwoPi * 0.041 * t + 1.3 * std::sin(kTwoPi * 0.093 * t + p[2]);
  const double elevation = 1.25 * std::sin(kTwoPi * 0.052 * t + p[3]) +
                           0.2 * std::sin(kTwoPi * 0.21 * t + p[4]);
  const Eigen::Vector3d dir(std::cos(elevation) * std::cos(azimuth),
                            std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  auto& actuator = act[config_.wand_actuator];
  actuator.position_m = centre + r * dir;
  actuator.orientation = rotation_z(kTwoPi * 0.047 * t + p[5]) *
                         rotation_y(1.4 * std::sin(kTwoPi * 0.061 * t + p[6])) *
                         rotation_x(kTwoPi * 0.057 * t + 1.1 * std::sin(kTwoPi * 0.13 * t + p[7]));
}

}  // namespace metrack::sim
