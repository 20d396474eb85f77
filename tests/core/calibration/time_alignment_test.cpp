// Time alignment of an optical reference (core/calibration/time_alignment.h):
// a reference shifted by a known offset is recovered within 2 ms (issue 11's
// acceptance), on synthetic signals and on the simulated rig's gait (the
// pipeline's uncalibrated distances against the motion model's truth); a
// recording without motion is refused by name.
#include "core/calibration/time_alignment.h"

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/sim/motion.h"
#include "tests/support/sim_fixture.h"

namespace metrack::calibration {
namespace {

constexpr double kFrameRateHz = 48000.0 / 512.0;
constexpr double kReferenceRateHz = 200.0;

// A reference of `truth` sampled at 200 Hz on a clock `offset_s` behind the
// ME clock: the sample stamped t happened at ME time t + offset_s.
template <typename Truth>
TimeSeries reference_of(Truth truth, double duration_s, double offset_s) {
  TimeSeries r;
  for (int i = 0; i < static_cast<int>(duration_s * kReferenceRateHz); ++i) {
    const double t = i / kReferenceRateHz;
    r.time_s.push_back(t);
    r.value.push_back(truth(t + offset_s));
  }
  return r;
}

TEST(TimeAlignment, RecoversKnownOffsetsOfSyntheticMotion) {
  // Three pairs of aperiodic motion; the ME estimates are scaled, biased and noisy.
  const auto truth = [](int p) {
    return [p](double t) {
      return 0.3 + 0.05 * std::sin(2.1 * t + p) + 0.03 * std::sin(5.3 * t + 2.0 * p) +
             0.02 * std::sin(0.7 * t * t / 10.0 + p);
    };
  };
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.004);
  const double duration_s = 30.0;
  for (const double offset_s : {0.137, -0.640, 1.3}) {
    std::vector<TimeSeries> me(3), reference;
    for (int p = 0; p < 3; ++p) {
      for (int k = 0; k < static_cast<int>(duration_s * kFrameRateHz); ++k) {
        const double t = k / kFrameRateHz;
        me[p].time_s.push_back(t);
        me[p].value.push_back(0.8 * truth(p)(t) + 0.05 + noise(rng));
      }
      reference.push_back(reference_of(truth(p), duration_s, offset_s));
    }
    // Invalid estimates (n/a) are skipped.
    me[1].value[100] = std::nan("");
    const AlignmentResult r = align_reference(me, reference);
    EXPECT_NEAR(r.offset_s, offset_s, 0.002) << offset_s;
    EXPECT_GT(r.correlation, 0.95);
    EXPECT_LT(r.next_best_correlation, r.correlation);
  }
}

std::vector<TimeSeries> simulated_me(sim::Scenario scenario, double duration_s,
                                     sim::MotionConfig* motion, int* pairs) {
  sim::Simulator simulator(test::sim_config(scenario, "default"));
  *motion = test::sim_config(scenario, "default").motion;
  FramePipeline pipeline(simulator.rig(), test::options_for(simulator));
  *pairs = simulator.rig().pair_count();
  std::vector<TimeSeries> me(static_cast<std::size_t>(*pairs));
  test::run_sim(simulator, pipeline, static_cast<int>(duration_s * kFrameRateHz),
                [&](const FrameResult& f) {
                  for (std::size_t p = 0; p < f.pairs.size(); ++p) {
                    me[p].time_s.push_back(f.time_s);
                    me[p].value.push_back(f.pairs[p].valid ? f.pairs[p].distance_uncalibrated_m
                                                           : std::nan(""));
                  }
                });
  return me;
}

std::vector<TimeSeries> simulated_reference(const sim::MotionConfig& config, int pairs,
                                            double duration_s, double offset_s) {
  const sim::MotionModel motion(config);
  std::vector<TimeSeries> reference(static_cast<std::size_t>(pairs));
  const int sensors = 4;
  for (int p = 0; p < pairs; ++p)
    reference[static_cast<std::size_t>(p)] = reference_of(
        [&, p](double t) {
          std::vector<sim::NodePose> act, sen;
          motion.poses(t, act, sen);
          return (sen[static_cast<std::size_t>(p % sensors)].position_m -
                  act[static_cast<std::size_t>(p / sensors)].position_m)
              .norm();
        },
        duration_s, offset_s);
  return reference;
}

TEST(TimeAlignment, RecoversKnownOffsetsOnTheSimulatedGait) {
  sim::MotionConfig motion;
  int pairs = 0;
  const double duration_s = 30.0;
  const std::vector<TimeSeries> me =
      simulated_me(sim::Scenario::kGait, duration_s, &motion, &pairs);
  ASSERT_EQ(pairs, 8);
  for (const double offset_s : {0.137, -0.640}) {
    const AlignmentResult r =
        align_reference(me, simulated_reference(motion, pairs, duration_s, offset_s));
    std::printf(
        "  offset %+.3f s: estimated %+.4f s, correlation %.4f (next best %.4f), "
        "%zu samples\n",
        offset_s, r.offset_s, r.correlation, r.next_best_correlation, r.samples);
    EXPECT_NEAR(r.offset_s, offset_s, 0.002);
  }
}

TEST(TimeAlignment, ARecordingWithoutMotionIsRefused) {
  sim::MotionConfig motion;
  int pairs = 0;
  const std::vector<TimeSeries> me = simulated_me(sim::Scenario::kStatic, 5.0, &motion, &pairs);
  try {
    align_reference(me, simulated_reference(motion, pairs, 5.0, 0.2));
    FAIL() << "a static recording was aligned";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("too little motion"), std::string::npos) << e.what();
  }
  EXPECT_THROW(align_reference(me, {}), Error);
}

}  // namespace
}  // namespace metrack::calibration
