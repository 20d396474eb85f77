#pragma once
// Trajectories of the simulated rig's nodes (docs/dev/architecture.md#simulated-rig). World frame:
// x forward (walking direction), y to the subject's left, z up; metres, seconds.
// Everything is a closed-form function of time, so any sample can be evaluated
// in any order and a recording of any length needs constant memory.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace metrack::sim {

struct NodePose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();  // columns: node axes in world
};

// kStatic: the gait frozen at t = 0 (a still rig, for the pipeline's tests);
// kStand: the subject standing still in the neutral posture (hip and knee
// straight, a static trial for the knee angles, docs/dev/knee-angles.md).
enum class Scenario { kGait, kWand, kStatic, kStand };
Scenario parse_scenario(const std::string& name);  // throws metrack::Error
std::string to_string(Scenario s);

// A simulated subject: body size and where the nodes sit on the limbs. Drawn
// from the recording seed, so the gait recordings of a study differ in both.
struct Subject {
  double thigh_length_m = 0.43;
  double shank_length_m = 0.43;
  double hip_width_m = 0.18;
  double hip_height_m = 0.92;
  double thigh_sensor_fraction = 0.6;     // along the thigh from the hip
  double shank_actuator_fraction = 0.35;  // along the shank from the knee
  double thigh_sensor_offset_m = 0.07;    // lateral of the femur (outer side)
  double shank_actuator_offset_m = 0.05;  // lateral of the tibia
  Eigen::Matrix3d mount[6];  // small mounting rotations: A0, A1, S0, S1 (body), spare
  static Subject draw(std::uint64_t seed);
};

struct MotionConfig {
  Scenario scenario = Scenario::kGait;
  double speed_m_per_s = 1.0;
  std::uint64_t seed = 1;
  int wand_actuator = 0;  // the pair a wand recording moves
  int wand_sensor = 0;
};

// The standard layout: actuators A0 (right shank), A1 (left shank); sensors
// S0 (left thigh), S1 (right thigh), S2 (stand right of the treadmill),
// S3 (stand left), both stands 50 cm high.
class MotionModel {
 public:
  explicit MotionModel(const MotionConfig& config);

  void poses(double t_s, std::vector<NodePose>& actuators, std::vector<NodePose>& sensors) const;

  // Whether a sensor node is body-worn (motion artefacts apply).
  static bool sensor_is_body_worn(int sensor) { return sensor < 2; }
  // Heel-strike phase (0..1 of the stride) of each leg at time t, for artefacts.
  double stride_phase(double t_s, int leg) const;
  const Subject& subject() const { return subject_; }
  // The knee model's flexion of a leg (0 right, 1 left) at time t, radians:
  // the shank turns by it about the thigh's medio-lateral (y) axis, with no
  // ab/adduction or axial rotation at the knee. 0 when standing.
  double knee_flexion_rad(double t_s, int leg) const;

 private:
  void gait(double t, std::vector<NodePose>& act, std::vector<NodePose>& sen) const;
  void wand(double t, std::vector<NodePose>& act, std::vector<NodePose>& sen) const;

  MotionConfig config_;
  Subject subject_;
  double stride_hz_ = 0.9;
  double hip_amplitude_rad_ = 0.35, hip_offset_rad_ = 0.14;
  double knee_stance_rad_ = 0.26, knee_swing_rad_ = 1.05;
  double phase_jitter_[4] = {0, 0, 0, 0};  // slow stride-to-stride variability
  double wand_phases_[12] = {};
  Eigen::Vector3d stand_right_, stand_left_;
  Eigen::Matrix3d stand_mount_[2];
  Eigen::Matrix3d wand_sensor_orientation_;
};

Eigen::Matrix3d rotation_x(double a);
Eigen::Matrix3d rotation_y(double a);
Eigen::Matrix3d rotation_z(double a);

}  // namespace metrack::sim
