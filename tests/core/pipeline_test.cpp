#include "core/pipeline.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/frame_time.h"
#include "core/stream_processor.h"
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
      invalid =
          !r.pairs[0].valid && r.pairs[0].reason == InvalidReason::kClipping && r.pairs[4].valid;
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

// Seeking (a replay from part-way, `process --from`): a pipeline that starts
// at seek_start_sample(t) with first_sample set, fed the recording from
// there, gives every frame from t on as the run from sample 0 does. The
// carriers' phasors are evaluated at the recording's sample index (a run
// that starts its own count at 0 would see every carrier rotated), and the
// pre-roll lets the window fill and the equalizer settle.
TEST(Pipeline, ASeekedStartGivesTheFramesOfTheWholeRun) {
  sim::Simulator simulator(test::sim_config(Scenario::kGait, "default"));
  const Rig& rig = simulator.rig();
  const int n = rig.frame_size, channels = simulator.channel_count();
  const int frames = 6 * 94;  // 6 s
  std::vector<float> samples(static_cast<std::size_t>(frames) * n * channels);
  simulator.render(samples.data(), frames * n);

  auto run = [&](SampleIndex first) {
    PipelineOptions o = test::options_for(simulator);
    o.first_sample = first;
    FramePipeline pipeline(rig, o);
    std::vector<FrameResult> out;
    FrameResult r = pipeline.make_result();
    for (SampleIndex s = first; s + n <= static_cast<SampleIndex>(frames) * n; s += n) {
      pipeline.process_frame(samples.data() + s * channels, r);
      out.push_back(r);
    }
    return out;
  };
  const auto whole = run(0);
  const double seek_s = 3.3;
  const SampleIndex first = seek_start_sample(seek_s, rig);
  ASSERT_GT(first, 0);
  EXPECT_EQ(first % n, 0);
  // The first frame at or after seek_s starts its window at least the
  // pre-roll after the first sample read.
  EXPECT_LE(static_cast<double>(first) / rig.sample_rate_hz,
            seek_s - 0.5 * rig.matched_filter_length / rig.sample_rate_hz - kSeekPrerollS);
  const auto seeked = run(first);
  const std::size_t offset = static_cast<std::size_t>(first / n);
  ASSERT_EQ(seeked.size() + offset, whole.size());
  EXPECT_FALSE(seeked.front().window_full);  // the window fills again
  int compared = 0;
  for (std::size_t k = 0; k < seeked.size(); ++k) {
    const FrameResult& a = whole[k + offset];
    const FrameResult& b = seeked[k];
    ASSERT_EQ(a.end, b.end);
    ASSERT_DOUBLE_EQ(a.time_s, b.time_s);
    if (b.time_s < seek_s) continue;
    ++compared;
    for (std::size_t p = 0; p < a.pairs.size(); ++p) {
      ASSERT_EQ(a.pairs[p].valid, b.pairs[p].valid) << p << " at " << b.time_s;
      if (!a.pairs[p].valid) continue;
      // Equal to float rounding: the only difference is the equalizer's
      // start-up state, decayed by ~1e-13 over the pre-roll.
      EXPECT_NEAR(a.pairs[p].distance_m, b.pairs[p].distance_m, 1e-9) << p << " at " << b.time_s;
    }
  }
  EXPECT_GT(compared, 200);
  // The coil current phasors (absolute, unlike the X/I ratios a distance is
  // made of) are the whole run's too; a pipeline that counted the same
  // samples from 0 would see each carrier rotated by 2 pi f first / fs.
  const FrameResult& a = whole.back();
  const FrameResult& b = seeked.back();
  for (std::size_t c = 0; c < a.coil_current_a.size(); ++c)
    EXPECT_LT(std::abs(a.coil_current_a[c] - b.coil_current_a[c]),
              1e-9 * std::abs(a.coil_current_a[c]))
        << "coil " << c;
  PipelineOptions o = test::options_for(simulator);
  FramePipeline unaware(rig, o);
  FrameResult r = unaware.make_result();
  for (SampleIndex s = first; s + n <= static_cast<SampleIndex>(frames) * n; s += n)
    unaware.process_frame(samples.data() + s * channels, r);
  double rotated = 0.0;
  for (std::size_t c = 0; c < a.coil_current_a.size(); ++c)
    rotated = std::max(rotated, std::abs(a.coil_current_a[c] - r.coil_current_a[c]) /
                                    std::abs(a.coil_current_a[c]));
  EXPECT_GT(rotated, 1e-3);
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
