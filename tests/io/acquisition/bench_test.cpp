// The characterization workbench's acquisition (io/acquisition/bench.h) on the
// simulated bench and on replays: every sample is averaged (lossless, checked
// against a file of known length), the fit of what it averaged matches the
// simulator's truth as the paper's method promises (0.3 Hz, 3 %, 3 deg), the
// session it records holds exactly the averaged samples and the fit, clip
// protection stops the noise, and bad setups are refused by name.
#include "io/acquisition/bench.h"

#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "core/units.h"
#include "io/audio_file.h"
#include "io/jobs/characterize_job.h"
#include "io/session_h5/characterization_session.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using namespace std::chrono_literals;

BenchSourceOptions simulated(const std::string& element, bool fast = true) {
  BenchSourceOptions o;
  o.kind = BenchSourceKind::kSimulated;
  o.sim_element = element;
  o.seed = 3;
  o.fast = fast;
  return o;
}

// Runs until `seconds` of audio are averaged (or 60 s of wall time pass).
void average_for(Bench& bench, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (bench.status().seconds < seconds && std::chrono::steady_clock::now() < deadline) {
    ASSERT_EQ(bench.poll().kind, BenchEvent::Kind::kNone);
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_GE(bench.status().seconds, seconds);
}

class BenchElements : public ::testing::TestWithParam<const char*> {};

TEST_P(BenchElements, FitsWhatItAveragedAsTheTruthSays) {
  test::TempDir dir;
  Bench bench;
  BenchSetup setup;
  setup.element = GetParam();
  bench.open(simulated(GetParam()), setup);
  ASSERT_NE(bench.truth(), nullptr);
  const std::string path = dir.file("c.h5");
  bench.start(path);
  average_for(bench, 30.0);
  const BenchStatus live = bench.status();
  ASSERT_TRUE(live.progress.has_value());
  EXPECT_TRUE(live.progress->ready) << live.progress->worst_error;
  const characterization::CharacterizationSnapshot snap = bench.stop();
  EXPECT_EQ(bench.status().dropped_frames, 0u);
  const characterization::CharacterizationResult r =
      characterization::characterize(snap, characterizer_config(setup));
  const sim::CharacterizationTruth& truth = *bench.truth();
  EXPECT_NEAR(r.fit.response.center_frequency_hz, truth.peak_frequency_hz, 0.3);
  EXPECT_NEAR(r.fit.sensitivity_v_per_t / truth.peak_sensitivity_v_per_t, 1.0, 0.03);
  ASSERT_EQ(r.fit.carrier_phase_rad.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    const double truth_rad = truth.residual_phase_rad(r.fit.response, r.fit.carrier_hz[k]);
    EXPECT_LT(std::abs(rad_to_deg(std::remainder(r.fit.carrier_phase_rad[k] - truth_rad, kTwoPi))),
              3.0)
        << r.fit.carrier_hz[k];
  }
  // The session holds exactly the averaged samples, and the fit.
  EXPECT_EQ(bench.finish(r.transfer, "{\"fc\": 1}"), path);
  const CharacterizationSessionReader reader(path);
  EXPECT_EQ(reader.frames(), static_cast<std::int64_t>(snap.frames));
  EXPECT_EQ(reader.setup().element, GetParam());
  const CharacterizationSessionData data = reader.read_all();
  EXPECT_TRUE(data.has_results);
  EXPECT_EQ(data.fit_json, "{\"fc\": 1}");
  EXPECT_EQ(data.transfer.segments, r.transfer.segments);

  // Replayed through the bench, the session averages and fits to the same
  // numbers, with its stored setup (the panel's reference sensitivity is not used).
  Bench replay;
  BenchSourceOptions o;
  o.kind = BenchSourceKind::kReplay;
  o.replay_path = path;
  o.fast = true;
  BenchSetup other;
  other.reference_sensitivity_v_per_t = 1.0;
  replay.open(o, other);
  EXPECT_EQ(replay.setup().element, GetParam());
  replay.start();
  BenchEvent ev;
  for (int k = 0; k < 3000 && ev.kind == BenchEvent::Kind::kNone; ++k) {
    std::this_thread::sleep_for(10ms);
    ev = replay.poll();
  }
  ASSERT_EQ(ev.kind, BenchEvent::Kind::kEnded) << ev.message;
  const auto again =
      characterization::characterize(replay.stop(), characterizer_config(replay.setup()));
  EXPECT_EQ(again.frames, snap.frames);
  EXPECT_EQ(again.fit.response.center_frequency_hz, r.fit.response.center_frequency_hz);
  EXPECT_EQ(again.fit.sensitivity_v_per_t, r.fit.sensitivity_v_per_t);
  EXPECT_EQ(again.fit.carrier_phase_rad, r.fit.carrier_phase_rad);
}

INSTANTIATE_TEST_SUITE_P(TableA1, BenchElements, ::testing::Values("S1-Y", "S3-Z"));

// A replay of a sweep of known length: the averages hold every frame of the
// file, and fit exactly as `metrack characterize` fits the file.
TEST(Bench, AveragesEveryFrameOfAReplay) {
  test::TempDir dir;
  CharacterizationSimOptions sim;
  sim.element = "S0-Y";
  sim.duration_s = 12.345;
  sim.out_dir = dir.file("sweep");
  const CharacterizationSimResult made = simulate_characterization(sim);
  const AudioInfo info = AudioReader(made.audio_path).info();

  Bench bench;
  BenchSourceOptions o;
  o.kind = BenchSourceKind::kReplay;
  o.replay_path = made.audio_path;
  o.fast = true;
  BenchSetup setup;
  setup.reference_sensitivity_v_per_t = made.reference_sensitivity_v_per_t;
  bench.open(o, setup);
  bench.start();
  BenchEvent ev;
  for (int k = 0; k < 3000 && ev.kind == BenchEvent::Kind::kNone; ++k) {
    std::this_thread::sleep_for(10ms);
    ev = bench.poll();
  }
  ASSERT_EQ(ev.kind, BenchEvent::Kind::kEnded) << ev.message;
  const characterization::CharacterizationSnapshot snap = bench.stop();
  EXPECT_EQ(snap.frames, static_cast<std::size_t>(info.frames));
  EXPECT_EQ(bench.status().dropped_frames, 0u);

  CharacterizeOptions c;
  c.audio_path = made.audio_path;
  c.reference_sensitivity_v_per_t = made.reference_sensitivity_v_per_t;
  const CharacterizeReport cli = run_characterize(c);
  const auto gui = characterization::characterize(snap, characterizer_config(setup));
  EXPECT_EQ(gui.fit.response.center_frequency_hz, cli.result.fit.response.center_frequency_hz);
  EXPECT_EQ(gui.fit.sensitivity_v_per_t, cli.result.fit.sensitivity_v_per_t);
  EXPECT_EQ(gui.fit.carrier_phase_rad, cli.result.fit.carrier_phase_rad);
}

TEST(Bench, ResetStartsTheAveragesAgain) {
  Bench bench;
  bench.open(simulated("S0-X"), {});
  bench.start();
  average_for(bench, 10.0);
  bench.reset_averages();
  const BenchStatus after = bench.status();
  EXPECT_LT(after.seconds, 10.0);
  EXPECT_FALSE(after.progress.has_value());
  bench.stop();
}

TEST(Bench, ClipProtectionStopsTheNoise) {
  Bench bench;
  BenchSetup setup;
  setup.noise_rms_v = 1.0;
  setup.driver_a_per_v = 1.0;  // 500 uT rms: S0-X's 131.9 kV/T gives tens of volts
  bench.open(simulated("S0-X"), setup);
  bench.start();
  BenchEvent ev;
  for (int k = 0; k < 500 && ev.kind == BenchEvent::Kind::kNone; ++k) {
    std::this_thread::sleep_for(10ms);
    ev = bench.poll();
  }
  EXPECT_EQ(ev.kind, BenchEvent::Kind::kClipped);
  EXPECT_NE(ev.message.find("ME channel clipped"), std::string::npos) << ev.message;
  EXPECT_FALSE(bench.running());
}

TEST(Bench, RefusesImpossibleSetups) {
  Bench bench;
  BenchSetup setup;
  setup.reference_sensitivity_v_per_t = 0.0;
  EXPECT_NE(test::error_message([&] {
              bench.open(simulated("S0-X"), setup);
            }).find("reference sensitivity must be positive"),
            std::string::npos);
  setup = {};
  setup.noise_low_hz = 7500.0;
  EXPECT_NE(test::error_message([&] {
              bench.open(simulated("S0-X"), setup);
            }).find("cover the resonance range"),
            std::string::npos);
  EXPECT_NE(test::error_message([&] { bench.open(simulated("S9-Q"), {}); }).find("S9-Q"),
            std::string::npos);
  BenchSourceOptions same = simulated("S0-X");
  same.kind = BenchSourceKind::kReplay;
  EXPECT_NE(test::error_message([&] { bench.open(same, {}); }).find("no file"), std::string::npos);
  EXPECT_FALSE(bench.opened());
}

}  // namespace
}  // namespace metrack::io
