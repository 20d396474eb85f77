#include "core/pipeline.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/stream.h"
#include "tests/support/sim_fixture.h"

namespace metrack {
namespace {

using sim::Scenario;

// float32 samples carry 24 bits: the demodulated amplitude is good to ~1e-8
// relative, the distance (a cube root) to a third of that.
constexpr double kStaticIdealTolM = 1e-6;
// The equalizer starts from rest while the (pre-rolled) sensor is already
// ringing: its start-up transient decays with the cut filter's poles (radius
// ~0.94 for S0-X) and is ~1e-3 of the field at the first window's first
// sample, ~1e-5 in distance over the first window only.
constexpr double kFirstWindowRelTol = 3e-5;

TEST(Pipeline, StaticIdealRigGivesTrueDistancesAtDesignTimeStamps) {
  sim::Simulator simulator(test::sim_config(Scenario::kStatic, "none"));
  FramePipeline pipeline(simulator.rig(), test::options_for(simulator));
  int frame = 0, estimates = 0;
  test::run_sim(simulator, pipeline, 60, [&](const FrameResult& r) {
    ++frame;
    EXPECT_EQ(r.end, frame * 512);
    // DESIGN 2 step 5: the first estimate ends at sample 2048.
    EXPECT_EQ(r.window_full, r.end >= 2048);
    if (!r.window_full) {
      for (const auto& p : r.pairs) EXPECT_EQ(p.reason, InvalidReason::kWindowFilling);
      return;
    }
    EXPECT_DOUBLE_EQ(r.time_s, (r.end - 960.5) / 48000.0);
    ++estimates;
    for (int a = 0; a < 2; ++a)
      for (int s = 0; s < 4; ++s) {
        const PairResult& p = r.pairs[4 * a + s];
        ASSERT_TRUE(p.valid) << to_string(p.reason);
        const double truth = simulator.true_distance_m(a, s, r.time_s);
        const double tol = r.end == 2048 ? kFirstWindowRelTol * truth : kStaticIdealTolM;
        EXPECT_NEAR(p.distance_m, truth, tol) << "A" << a << "-S" << s << " end " << r.end;
      }
  });
  EXPECT_EQ(estimates, 57);
}

TEST(Pipeline, CurrentsAreReadInAmperes) {
  sim::Simulator simulator(test::sim_config(Scenario::kStatic, "none"));
  FramePipeline pipeline(simulator.rig(), test::options_for(simulator));
  FrameResult last;
  test::run_sim(simulator, pipeline, 8, [&](const FrameResult& r) { last = r; });
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(std::abs(last.coil_current_a[j]), 0.48 * std::sqrt(2.0), 1e-6) << j;
}

TEST(Pipeline, RigPhasesGiveAbsoluteSignsAndPose) {
  auto config = test::sim_config(Scenario::kStatic, "none");
  config.imperfections.resonator_phase = true;  // -90 deg-ish phases, known to the rig
  config.rig_carrier_phases = true;
  sim::Simulator simulator(config);
  FramePipeline pipeline(simulator.rig(), test::options_for(simulator));
  FrameResult last;
  test::run_sim(simulator, pipeline, 10, [&](const FrameResult& r) { last = r; });
  std::vector<sim::NodePose> act, sen;
  simulator.node_poses(last.time_s, act, sen);
  for (int a = 0; a < 2; ++a)
    for (int s = 0; s < 4; ++s) {
      const PairResult& p = last.pairs[4 * a + s];
      ASSERT_TRUE(p.valid);
      EXPECT_EQ(p.phase_source, PhaseSource::kRig);
      EXPECT_LT(p.field.phase_residual_rms_rad, 1e-6);
      ASSERT_TRUE(p.pose_valid);
      // Truth in the actuator frame.
      const Eigen::Vector3d offset =
          act[a].orientation.transpose() * (sen[s].position_m - act[a].position_m);
      const Eigen::Matrix3d r_rel = act[a].orientation.transpose() * sen[s].orientation;
      EXPECT_NEAR(std::abs(p.pose.direction.dot(offset.normalized())), 1.0, 1e-9);
      EXPECT_LT((p.pose.rotation - r_rel.transpose()).norm(), 1e-6);
    }
}

TEST(Pipeline, NanSamplesGiveNaForTheirPairsThenRecover) {
  sim::Simulator simulator(test::sim_config(Scenario::kStatic, "none"));
  FramePipeline pipeline(simulator.rig(), test::options_for(simulator));
  const int ch = simulator.channel_count();
  std::vector<float> buf(512 * ch);
  FrameResult r = pipeline.make_result();
  std::vector<int> invalid_frames(8, 0);
  for (int f = 0; f < 30; ++f) {
    simulator.render(buf.data(), 512);
    if (f == 10) buf[100 * ch + 4] = std::nanf("");  // S1 element y
    pipeline.process_frame(buf.data(), r);
    if (!r.window_full) continue;
    for (int p = 0; p < 8; ++p) {
      if (r.pairs[p].valid) {
        EXPECT_TRUE(std::isfinite(r.pairs[p].distance_m));
        continue;
      }
      ++invalid_frames[p];
      EXPECT_EQ(r.pairs[p].reason, InvalidReason::kNonFinite);
      EXPECT_EQ(r.pairs[p].reason_channel, 4);
    }
    if (f == 29) {
      for (const auto& p : r.pairs) EXPECT_TRUE(p.valid);
    }
  }
  // Pairs with S1: A0-S1 and A1-S1, invalid while the NaN is within the window.
  for (int p = 0; p < 8; ++p) {
    if (p == 1 || p == 5)
      EXPECT_GE(invalid_frames[p], 4) << p;
    else
      EXPECT_EQ(invalid_frames[p], 0) << p;
  }
}

TEST(Pipeline, ClippingIsFlaggedAndMarksEstimatesInvalid) {
  sim::Simulator simulator(test::sim_config(Scenario::kStatic, "none"));
  FramePipeline pipeline(simulator.rig(), test::options_for(simulator));
  const int ch = simulator.channel_count();
  std::vector<float> buf(512 * ch);
  FrameResult r = pipeline.make_result();
  bool flagged = false, invalid = false;
  for (int f = 0; f < 8; ++f) {
    simulator.render(buf.data(), 512);
    if (f == 6) buf[7 * ch + 13] = 1.0f;  // shunt of A0 coil y at full scale
    pipeline.process_frame(buf.data(), r);
    if (f == 6) {
      flagged = r.channel_clipped[13] == 1;
      invalid = !r.pairs[0].valid && r.pairs[0].reason == InvalidReason::kClipping &&
                r.pairs[4].valid;
    }
  }
  EXPECT_TRUE(flagged);
  EXPECT_TRUE(invalid);
}

TEST(Pipeline, SilentCoilMarksItsPairs) {
  sim::Simulator simulator(test::sim_config(Scenario::kStatic, "none"));
  simulator.set_coil_current_scale(4, 0.0);  // A1, coil y
  FramePipeline pipeline(simulator.rig(), test::options_for(simulator));
  FrameResult last;
  test::run_sim(simulator, pipeline, 8, [&](const FrameResult& r) { last = r; });
  for (int p = 0; p < 8; ++p) {
    if (p >= 4) {
      EXPECT_FALSE(last.pairs[p].valid);
      EXPECT_EQ(last.pairs[p].reason, InvalidReason::kCoilSilent);
      EXPECT_EQ(last.pairs[p].reason_channel, 4);
    } else {
      EXPECT_TRUE(last.pairs[p].valid);
    }
  }
}

TEST(StreamProcessor, AnyPushSizesGiveTheSameEstimatesAsWholeFrames) {
  auto config = test::sim_config(Scenario::kGait, "default", 3);
  sim::Simulator a(config), b(config);
  const int ch = a.channel_count();
  const int total = 512 * 40 + 300;  // a trailing partial frame gives no estimate
  std::vector<float> samples(static_cast<std::size_t>(total) * ch);
  a.render(samples.data(), total);
  FramePipeline p1(a.rig(), test::options_for(a)), p2(b.rig(), test::options_for(b));
  std::vector<double> d1, d2;
  StreamProcessor s1(p1, [&](const FrameResult& r) { d1.push_back(r.pairs[2].distance_m); });
  s1.push(samples);
  StreamProcessor s2(p2, [&](const FrameResult& r) { d2.push_back(r.pairs[2].distance_m); });
  std::mt19937 g(5);
  std::size_t at = 0;
  while (at < static_cast<std::size_t>(total)) {
    const std::size_t n = std::min<std::size_t>(g() % 1300, total - at);
    s2.push(std::span<const float>(samples).subspan(at * ch, n * ch));
    at += n;
  }
  ASSERT_EQ(d1.size(), 40u);
  ASSERT_EQ(d2.size(), 40u);
  for (std::size_t i = 0; i < d1.size(); ++i) {
    if (std::isnan(d1[i])) {
      EXPECT_TRUE(std::isnan(d2[i]));
    } else {
      EXPECT_EQ(d1[i], d2[i]) << i;  // bit-identical: the same frames
    }
  }
  EXPECT_EQ(s1.pending_samples(), 300);
}

}  // namespace
}  // namespace metrack
