// Validity on wiring faults (docs/dev/architecture.md#validity): an estimate
// is valid only when every row and column of its field matrix stands above
// the noise the probes measure and carries a dipole field's share of the
// energy. Each fault below is one a real interface shows; none may give a
// valid distance, and a healthy rig must stay valid.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "core/pipeline.h"
#include "core/sim/simulator.h"
#include "tests/support/sim_fixture.h"

namespace metrack {
namespace {

using sim::Scenario;

// Frames of the simulator through a pipeline, with `edit` applied to every
// rendered frame (frame_size x channels, interleaved) before processing.
struct Counts {
  std::vector<int> valid, full;
  std::vector<std::vector<int>> reasons;  // [pair][reason]
  std::vector<std::vector<int>> channels;  // [pair]: reason_channel of invalid frames
};

Counts run(sim::Simulator& s, int frames,
           const std::function<void(float*, int, int)>& edit = nullptr) {
  FramePipeline pipeline(s.rig(), test::options_for(s));
  const int n = s.rig().frame_size, ch = s.channel_count();
  std::vector<float> buffer(static_cast<std::size_t>(n) * ch);
  FrameResult r = pipeline.make_result();
  Counts c;
  const int pairs = s.rig().pair_count();
  c.valid.assign(pairs, 0);
  c.full.assign(pairs, 0);
  c.reasons.assign(pairs, std::vector<int>(16, 0));
  c.channels.resize(pairs);
  for (int f = 0; f < frames; ++f) {
    s.render(buffer.data(), n);
    if (edit) edit(buffer.data(), n, ch);
    pipeline.process_frame(buffer.data(), r);
    if (!r.window_full) continue;
    for (int p = 0; p < pairs; ++p) {
      ++c.full[p];
      c.valid[p] += r.pairs[p].valid ? 1 : 0;
      ++c.reasons[p][static_cast<int>(r.pairs[p].reason)];
      if (!r.pairs[p].valid) c.channels[p].push_back(r.pairs[p].reason_channel);
    }
  }
  return c;
}

int element_channel(const Rig& rig, int sensor, int axis) {
  return rig.sensors[sensor].elements[axis].input_channel;
}

// Pairs of sensor s (actuator-major indices).
std::vector<int> pairs_of_sensor(const Rig& rig, int s) {
  std::vector<int> out;
  for (int a = 0; a < static_cast<int>(rig.actuators.size()); ++a)
    out.push_back(a * static_cast<int>(rig.sensors.size()) + s);
  return out;
}

constexpr int kFrames = 400;  // ~4.3 s at 93.75 Hz

TEST(Validity, AHealthyRigWithDefaultNoiseAndImperfectionsStaysValid) {
  sim::Simulator s(test::sim_config(Scenario::kGait, "default"));
  const Counts c = run(s, kFrames);
  for (std::size_t p = 0; p < c.full.size(); ++p)
    EXPECT_GE(c.valid[p], 0.99 * c.full[p]) << "pair " << p << ": " << c.valid[p] << " of "
                                            << c.full[p] << " valid";
}

TEST(Validity, ANoiseOnlyElementGivesNoValidEstimateAndIsNamed) {
  sim::Simulator s(test::sim_config(Scenario::kGait, "default"));
  const int channel = element_channel(s.rig(), 3, 0);
  std::mt19937 rng(7);
  // -60 dBFS RMS white noise in place of the element's signal.
  std::normal_distribution<float> noise(0.0f, 1e-3f);
  const Counts c = run(s, kFrames, [&](float* x, int n, int chs) {
    for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i) * chs + channel] = noise(rng);
  });
  for (int p : pairs_of_sensor(s.rig(), 3)) {
    EXPECT_EQ(c.valid[p], 0) << "pair " << p;
    // Most frames: its noise drowns the pair, and the element is named.
    EXPECT_GE(c.reasons[p][static_cast<int>(InvalidReason::kNoiseOnly)], 0.9 * c.full[p])
        << "pair " << p;
    EXPECT_EQ(c.reasons[p][static_cast<int>(InvalidReason::kNoiseOnly)] +
                  c.reasons[p][static_cast<int>(InvalidReason::kNotDipole)],
              c.full[p])
        << "pair " << p;
  }
  int named_noise = 0, noise_frames = 0;
  for (int p : pairs_of_sensor(s.rig(), 3))
    for (std::size_t k = 0; k < c.channels[p].size(); ++k) ++noise_frames, named_noise += c.channels[p][k] == channel;
  EXPECT_GE(named_noise, 0.9 * noise_frames);
  for (int p : pairs_of_sensor(s.rig(), 0)) EXPECT_GE(c.valid[p], 0.99 * c.full[p]);
}

TEST(Validity, ADigitalZeroElementGivesNoValidEstimate) {
  sim::Simulator s(test::sim_config(Scenario::kGait, "default"));
  const int channel = element_channel(s.rig(), 3, 2);
  const Counts c = run(s, kFrames, [&](float* x, int n, int chs) {
    for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i) * chs + channel] = 0.0f;
  });
  for (int p : pairs_of_sensor(s.rig(), 3)) {
    EXPECT_EQ(c.valid[p], 0) << "pair " << p;
    for (int named : c.channels[p]) EXPECT_EQ(named, channel);
  }
}

TEST(Validity, EveryElementFedOneCarrierGivesNoValidEstimate) {
  // The loopback's "every element fed one carrier": each element hears coil
  // A0.x's drive only (a rank-one field matrix), the shunts are intact.
  sim::Simulator s(test::sim_config(Scenario::kStatic, "none"));
  const Rig& rig = s.rig();
  const double f_hz = rig.actuators[0].coils[0].frequency_hz, fs = rig.sample_rate_hz;
  long long sample = 0;
  const Counts c = run(s, kFrames, [&](float* x, int n, int chs) {
    for (int i = 0; i < n; ++i, ++sample) {
      const float v = static_cast<float>(0.05 * std::sin(2.0 * M_PI * f_hz * sample / fs));
      for (const auto& node : rig.sensors)
        for (const auto& e : node.elements) x[static_cast<std::size_t>(i) * chs + e.input_channel] = v;
    }
  });
  for (std::size_t p = 0; p < c.full.size(); ++p) EXPECT_EQ(c.valid[p], 0) << "pair " << p;
}

TEST(Validity, ADistanceBeyondTheRangeIsOutOfRange) {
  sim::Simulator s(test::sim_config(Scenario::kStatic, "none"));
  PipelineOptions o = test::options_for(s);
  o.max_range_m = 0.01;  // every pair of the static scene lies farther
  FramePipeline pipeline(s.rig(), o);
  FrameResult last;
  test::run_sim(s, pipeline, 8, [&](const FrameResult& r) { last = r; });
  for (const auto& p : last.pairs) {
    EXPECT_FALSE(p.valid);
    EXPECT_EQ(p.reason, InvalidReason::kOutOfRange);
  }
}

TEST(Validity, TheNoiseFloorIsTheInjectedNoise) {
  // White noise of RMS sigma on one element, nothing else on it: a phasor
  // (2/L) sum v e^{-jwn} has E|X|^2 = 4 sigma^2 / L, before the equalizer's
  // gain at the probes; with an ideal element (G = 0 dB, flat) that gain is 1.
  sim::SimulationConfig config = test::sim_config(Scenario::kStatic, "none");
  sim::Simulator s(config);
  Rig rig = s.rig();
  for (auto& node : rig.sensors)
    for (auto& e : node.elements) e.gain_db = 0.0;  // flat element: unity equalizer
  const int channel = rig.sensors[1].elements[1].input_channel;
  const double sigma = 1e-3;
  PipelineOptions o = test::options_for(s);
  FramePipeline pipeline(rig, o);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  const int n = rig.frame_size;
  std::vector<float> x(static_cast<std::size_t>(n) * s.channel_count(), 0.0f);
  FrameResult r = pipeline.make_result();
  for (int f = 0; f < 600; ++f) {
    for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i) * s.channel_count() + channel] =
        static_cast<float>(noise(rng));
    pipeline.process_frame(x.data(), r);
  }
  const double expected_v = std::sqrt(4.0 / rig.matched_filter_length) * sigma * rig.input_full_scale_v;
  EXPECT_NEAR(r.element_noise_v[4], expected_v, 0.25 * expected_v);
  EXPECT_EQ(r.element_noise_v[0], 0.0);
}

}  // namespace
}  // namespace metrack
