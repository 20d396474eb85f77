// Stride events on the simulator's own motion (core/sim/motion.h), without
// audio: the true thigh-shank distances of both legs, against the stride
// phase the motion model walks by (its truth, MotionModel::stride_phase).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/gait/gait_analysis.h"
#include "core/sim/motion.h"

namespace metrack::gait {
namespace {

constexpr double kFrameS = 512.0 / 48000.0;
// The swing-phase knee flexion peak of the simulated gait (motion.cpp: bump
// at phase 0.72): the thigh-shank distance is smallest there.
constexpr double kSwingPeakPhase = 0.72;

// Times at which `leg`'s stride phase passes `phase`, within [t0, t1].
std::vector<double> phase_crossings(const sim::MotionModel& m, int leg, double phase, double t0,
                                    double t1) {
  std::vector<double> out;
  const double dt = 0.001;
  const auto rel = [&](double t) {
    double d = m.stride_phase(t, leg) - phase;
    return d - std::floor(d);  // 0..1 after the crossing
  };
  for (double t = t0; t + dt <= t1; t += dt) {
    const double a = rel(t), b = rel(t + dt);
    if (b < a) {  // wrapped: crossed between t and t + dt
      const double frac = (1.0 - a) / (1.0 - a + b);
      out.push_back(t + frac * dt);
    }
  }
  return out;
}

class SimMotionGait : public ::testing::TestWithParam<double> {};

TEST_P(SimMotionGait, EventsSitAtTheSwingPeakAndStrideTimesMatchTheMotionModel) {
  sim::MotionConfig cfg;
  cfg.speed_m_per_s = GetParam();
  cfg.seed = 4;
  const sim::MotionModel motion(cfg);
  std::vector<sim::NodePose> act, sen;
  GaitInput in;
  in.pairs = {{"A1-S0", {}}, {"A0-S1", {}}};  // left knee, right knee
  in.knee_pair = {0, 1};
  const double duration_s = 90.0;
  for (double t = 0.5 * kFrameS; t < duration_s; t += kFrameS) {
    motion.poses(t, act, sen);
    in.time_s.push_back(t);
    in.pairs[0].distance_m.push_back((act[1].position_m - sen[0].position_m).norm());
    in.pairs[1].distance_m.push_back((act[0].position_m - sen[1].position_m).norm());
  }
  const GaitReport rep = analyze_gait(in);
  for (Leg l : kLegs) {
    const LegReport& leg = rep.leg(l);
    const int sim_leg = l == Leg::kRight ? 0 : 1;  // motion.cpp: 0 right, 1 left
    SCOPED_TRACE(to_string(l));
    const std::vector<double> truth =
        phase_crossings(motion, sim_leg, kSwingPeakPhase, in.time_s.front(), in.time_s.back());
    ASSERT_EQ(leg.event_times_s.size(), truth.size());
    double worst = 0;
    for (std::size_t k = 0; k < truth.size(); ++k)
      worst = std::max(worst, std::abs(leg.event_times_s[k] - truth[k]));
    EXPECT_LT(worst, 0.03);
    const double true_stride =
        (truth.back() - truth.front()) / static_cast<double>(truth.size() - 1);
    EXPECT_EQ(leg.strides.size() + 1, truth.size());
    EXPECT_NEAR(leg.stride_time_s.mean, true_stride, 0.002 * true_stride);
    EXPECT_NEAR(leg.cadence_steps_per_min, 120.0 / true_stride, 0.002 * 120.0 / true_stride);
    std::printf("%.1f m/s %s: stride %.4f s (truth %.4f s), worst event offset %.1f ms\n",
                GetParam(), to_string(l), leg.stride_time_s.mean, true_stride, 1e3 * worst);
  }
  // The legs are half a stride apart in the model.
  const double stride = rep.leg(Leg::kLeft).stride_time_s.mean;
  EXPECT_NEAR(rep.step_time_left_to_right_s.mean, 0.5 * stride, 0.01 * stride);
  EXPECT_NEAR(rep.step_time_right_to_left_s.mean, 0.5 * stride, 0.01 * stride);
}

INSTANTIATE_TEST_SUITE_P(Speeds, SimMotionGait, ::testing::Values(0.5, 1.0, 1.5));

}  // namespace
}  // namespace metrack::gait
