#include "core/sim/simulator.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/units.h"
#include "tests/support/sim_fixture.h"

namespace metrack::sim {
namespace {

std::vector<float> render(Simulator& s, int n) {
  std::vector<float> v(static_cast<std::size_t>(n) * s.channel_count());
  s.render(v.data(), n);
  return v;
}

TEST(Simulator, DeterministicPerSeed) {
  auto c = test::sim_config(Scenario::kGait, "default", 11);
  Simulator a(c), b(c);
  EXPECT_EQ(render(a, 5000), render(b, 5000));
  c.motion.seed = 12;
  Simulator d(c);
  EXPECT_NE(render(a, 5000), render(d, 5000));
}

TEST(Simulator, RenderingInPiecesEqualsRenderingAtOnce) {
  auto c = test::sim_config(Scenario::kGait, "default", 4);
  Simulator a(c), b(c);
  const auto whole = render(a, 3000);
  std::vector<float> parts;
  for (int n : {1, 7, 16, 100, 876, 2000}) {
    const auto p = render(b, n);
    parts.insert(parts.end(), p.begin(), p.end());
  }
  EXPECT_EQ(whole, parts);
}

TEST(Simulator, RigSeedFixesHardwareApartFromRecordingSeed) {
  auto c1 = test::sim_config(Scenario::kGait, "default", 1);
  auto c2 = test::sim_config(Scenario::kWand, "default", 99);
  const Simulator a(c1), b(c2);
  for (std::size_t s = 0; s < 4; ++s)
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(a.hardware().elements[s][i].axis, b.hardware().elements[s][i].axis);
      EXPECT_EQ(a.hardware().elements[s][i].sensitivity_v_per_t,
                b.hardware().elements[s][i].sensitivity_v_per_t);
    }
  c2.rig_seed = 2;
  const Simulator d(c2);
  EXPECT_NE(a.hardware().elements[0][0].axis, d.hardware().elements[0][0].axis);
}

TEST(Simulator, SwitchingOneImperfectionOffLeavesTheOthers) {
  auto c = test::sim_config(Scenario::kGait, "default");
  const Simulator a(c);
  c.imperfections.axis_tilt = false;
  const Simulator b(c);
  EXPECT_EQ(b.hardware().elements[2][1].axis, Eigen::Vector3d::UnitY());
  EXPECT_EQ(a.hardware().elements[2][1].sensitivity_v_per_t,
            b.hardware().elements[2][1].sensitivity_v_per_t);
  EXPECT_NE(a.hardware().elements[2][1].axis, Eigen::Vector3d::UnitY());
}

TEST(Simulator, ShuntChannelsCarryTheCoilCurrents) {
  Simulator s(test::sim_config(Scenario::kStatic, "none"));
  const auto v = render(s, 1920);
  const int ch = s.channel_count();
  for (int j = 0; j < 6; ++j) {
    // RMS of a sinusoid of 480 mA rms over 0.1 ohm, integer cycles in 1920 samples.
    double sum = 0;
    for (int n = 0; n < 1920; ++n) sum += double(v[n * ch + 12 + j]) * v[n * ch + 12 + j];
    EXPECT_NEAR(std::sqrt(sum / 1920), 0.048, 1e-6) << j;
  }
}

TEST(Simulator, GaitDistancesStayInTheRigsRange) {
  Simulator s(test::sim_config(Scenario::kGait, "default", 5));
  double lo = 1e9, hi = 0;
  for (double t = 0; t < 20; t += 0.01)
    for (int a = 0; a < 2; ++a)
      for (int n = 0; n < 4; ++n) {
        const double d = s.true_distance_m(a, n, t);
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
  EXPECT_GT(lo, 0.08);
  EXPECT_LT(hi, 0.75);
  // The shank-thigh pairs of the same leg move with the knee.
  double mn = 1e9, mx = 0;
  for (double t = 0; t < 5; t += 0.01) {
    const double d = s.true_distance_m(0, 1, t);
    mn = std::min(mn, d);
    mx = std::max(mx, d);
  }
  EXPECT_GT(mx - mn, 0.02);
}

TEST(Simulator, WandCoversTenToSixtyCentimetresAndAllDirections) {
  auto c = test::sim_config(Scenario::kWand, "default", 2);
  c.motion.wand_actuator = 1;
  c.motion.wand_sensor = 3;
  Simulator s(c);
  double lo = 1e9, hi = 0;
  Eigen::Vector3d sum_abs = Eigen::Vector3d::Zero();
  std::vector<NodePose> act, sen;
  for (double t = 0; t < 120; t += 0.05) {
    s.node_poses(t, act, sen);
    const Eigen::Vector3d d = act[1].position_m - sen[3].position_m;
    lo = std::min(lo, d.norm());
    hi = std::max(hi, d.norm());
    sum_abs += d.normalized().cwiseAbs();
  }
  EXPECT_GT(lo, 0.09);
  EXPECT_LT(lo, 0.16);
  EXPECT_GT(hi, 0.55);
  EXPECT_LT(hi, 0.61);
  EXPECT_GT(sum_abs.minCoeff() / sum_abs.maxCoeff(), 0.5);  // no axis starved
}

}  // namespace
}  // namespace metrack::sim

namespace metrack::sim {
namespace {

TEST(Rng, NormalHasGaussianMomentsAndTails) {
  Rng rng(123);
  const int n = 2000000;
  double s1 = 0, s2 = 0, s4 = 0;
  int beyond2 = 0, beyond3 = 0, beyond4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    s1 += x;
    s2 += x * x;
    s4 += x * x * x * x;
    beyond2 += std::abs(x) > 2.0;
    beyond3 += std::abs(x) > 3.0;
    beyond4 += std::abs(x) > 4.0;
  }
  // Standard errors at n = 2e6: mean 7e-4, variance 1e-3, kurtosis ~5e-3.
  EXPECT_NEAR(s1 / n, 0.0, 4e-3);
  EXPECT_NEAR(s2 / n, 1.0, 5e-3);
  EXPECT_NEAR(s4 / n, 3.0, 3e-2);
  // Two-sided tail probabilities of N(0,1): 4.550e-2, 2.700e-3, 6.334e-5.
  EXPECT_NEAR(beyond2 / double(n), 4.550e-2, 1e-3);
  EXPECT_NEAR(beyond3 / double(n), 2.700e-3, 2e-4);
  EXPECT_NEAR(beyond4 / double(n), 6.334e-5, 2.5e-5);
}

TEST(Rng, UniformIsInUnitInterval) {
  Rng rng(5);
  double lo = 1, hi = 0, sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = rng.uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);
}

}  // namespace
}  // namespace metrack::sim
