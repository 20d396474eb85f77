// The wiring verdicts on synthetic recordings of the default rig (six coils on outputs 0-5,
// shunts on inputs 12-17, sensor elements on 0-11) on 26 inputs, 18-25 not in the rig: tones of
// known amplitude on known inputs, white noise of known level elsewhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/sim/hardware.h"
#include "core/units.h"
#include "core/wiring/wiring_check.h"

namespace metrack::wiring {
namespace {

constexpr double kFs = 48000.0;
constexpr int kChannels = 26;
constexpr std::int64_t kFrames = 14400;  // 0.3 s
constexpr double kNoise = 1e-5;          // white noise sigma on every input but the dead ones

struct Tone {
  int input;
  double amplitude;
};

class Recorder {
 public:
  explicit Recorder(std::vector<int> dead = {}, std::vector<int> quiet = {})
      : dead_(std::move(dead)), quiet_(std::move(quiet)) {}
  // dead: digital zero; quiet: noise, but never a tone.
  Capture record(double f, const std::vector<Tone>& tones) {
    Capture c;
    c.channels = kChannels;
    c.frames = kFrames;
    c.samples.assign(static_cast<std::size_t>(kFrames * kChannels), 0.0f);
    std::normal_distribution<double> g(0.0, kNoise);
    for (std::int64_t n = 0; n < kFrames; ++n)
      for (int i = 0; i < kChannels; ++i) {
        if (is(dead_, i)) continue;
        double v = g(rng_);
        for (const Tone& t : tones)
          if (t.input == i && !is(quiet_, i))
            v += t.amplitude * std::cos(kTwoPi * f * static_cast<double>(n) / kFs + 0.4 * i);
        c.samples[static_cast<std::size_t>(n * kChannels + i)] = static_cast<float>(v);
      }
    return c;
  }

 private:
  static bool is(const std::vector<int>& v, int i) {
    return std::find(v.begin(), v.end(), i) != v.end();
  }
  std::vector<int> dead_, quiet_;
  std::mt19937_64 rng_{7};
};

// What each coil's output reaches: its shunt (0.1) and every sensor element (0.001 x (1 + s/4)),
// unless `route` sends it to another shunt.
std::vector<Capture> tones(const WiringPlan& plan, Recorder& rec,
                           const std::vector<int>& shunt_of_output,
                           std::vector<std::vector<Tone>> extra = {}) {
  std::vector<Capture> out;
  extra.resize(plan.outputs.size());
  for (std::size_t k = 0; k < plan.outputs.size(); ++k) {
    std::vector<Tone> t;
    if (shunt_of_output[k] >= 0) t.push_back({shunt_of_output[k], 0.1});
    if (shunt_of_output[k] >= 0)
      for (int s = 0; s < 12; ++s) t.push_back({s, 0.001 * (1.0 + s / 4.0)});
    for (const Tone& e : extra[k]) t.push_back(e);
    out.push_back(rec.record(plan.outputs[k].frequency_hz, t));
  }
  return out;
}

std::vector<int> as_the_rig_says(const WiringPlan& plan) {
  std::vector<int> s;
  for (const auto& p : plan.outputs) s.push_back(p.shunt_input);
  return s;
}

bool has_line(const WiringReport& r, const std::string& part) {
  const auto lines = r.lines();
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.find(part) != std::string::npos; });
}

TEST(WiringPlan, NamesEveryInputsRoleAndRefusesAChannelTheDeviceLacks) {
  const Rig rig = sim::default_rig();
  const WiringPlan plan = wiring_plan(rig, kChannels);
  ASSERT_EQ(plan.outputs.size(), 6u);
  EXPECT_EQ(plan.outputs[1].coil_name, "A0.y");
  EXPECT_EQ(plan.outputs[1].output, 1);
  EXPECT_EQ(plan.outputs[1].shunt_input, 13);
  EXPECT_EQ(plan.inputs[13].label(), "shunt of A0.y");
  EXPECT_EQ(plan.inputs[3].label(), "S1.x");
  EXPECT_EQ(plan.inputs[25].label(), "not in the rig");
  try {
    wiring_plan(rig, 15);
    FAIL() << "a device with 15 inputs accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("actuators[1].coils[0].current_channel = 15: the device has 15 input channels"),
              std::string::npos)
        << e.what();
  }
}

TEST(WiringCheck, TheRigsOwnWiringAgreesAndGivesTheTonesLevels) {
  const WiringPlan plan = wiring_plan(sim::default_rig(), kChannels);
  Recorder rec;
  const Capture silence = rec.record(0.0, {});
  const WiringReport r = analyse_wiring(plan, silence, tones(plan, rec, as_the_rig_says(plan)));
  EXPECT_TRUE(r.agrees()) << r.lines().back();
  for (const OutputResult& o : r.outputs) {
    EXPECT_EQ(o.verdict, OutputVerdict::kAsTheRigSays) << o.probe.coil_name;
    // 0.1 full scale: -20 dBFS; noise adds at most 1e-5 * a few -> 0.001 dB.
    EXPECT_NEAR(o.level_dbfs[static_cast<std::size_t>(o.probe.shunt_input)], -20.0, 0.01);
    // sensor element 8: 0.003 -> 20 log10(0.03) dB relative to the shunt.
    EXPECT_NEAR(o.level_dbfs[8] - o.level_dbfs[static_cast<std::size_t>(o.probe.shunt_input)],
                20.0 * std::log10(0.03), 0.01);
    EXPECT_EQ(o.heard.size(), 13u);  // its shunt and the 12 sensor elements
  }
  EXPECT_TRUE(has_line(r, "coil A0.x (output 0, 7425 Hz): heard on input 12 (its shunt, as the "
                          "rig says) at -20.0 dBFS and on 12 sensor elements"));
  EXPECT_EQ(r.lines().back(), "the wiring agrees with the rig");
}

TEST(WiringCheck, CrosstalkIsTheRatioOfTheTwoInputsLevels) {
  const WiringPlan plan = wiring_plan(sim::default_rig(), kChannels);
  Recorder rec;
  const Capture silence = rec.record(0.0, {});
  std::vector<std::vector<Tone>> extra(6);
  const double ratio = std::pow(10.0, -41.0 / 20.0);
  extra[0] = {{24, 0.1 * ratio}};            // an input the rig does not use
  extra[2] = {{15, 0.1 * 0.2}};              // A1.x's shunt hears A0.z at -14 dB: too strong
  const WiringReport r =
      analyse_wiring(plan, silence, tones(plan, rec, as_the_rig_says(plan), extra));
  const auto& o0 = r.outputs[0];
  EXPECT_NEAR(o0.level_dbfs[24] - o0.level_dbfs[12], -41.0, 0.05);
  EXPECT_TRUE(o0.agrees());
  EXPECT_TRUE(has_line(r, "input 24 (not in the rig: crosstalk -41.0 dB)"));
  EXPECT_EQ(r.inputs[24].verdict, InputVerdict::kUnusedHears);
  EXPECT_FALSE(r.outputs[2].agrees());
  EXPECT_EQ(r.outputs[2].strong_crosstalk, std::vector<int>{15});
  EXPECT_TRUE(has_line(r, "input 15 (shunt of A1.x: strong crosstalk -14.0 dB)"));
  EXPECT_FALSE(r.agrees());
}

TEST(WiringCheck, ASwappedPairOfShuntsIsNamedAsASwap) {
  const WiringPlan plan = wiring_plan(sim::default_rig(), kChannels);
  Recorder rec;
  const Capture silence = rec.record(0.0, {});
  std::vector<int> wired = as_the_rig_says(plan);
  std::swap(wired[1], wired[4]);  // A0.y and A1.y
  const WiringReport r = analyse_wiring(plan, silence, tones(plan, rec, wired));
  EXPECT_FALSE(r.agrees());
  ASSERT_EQ(r.swaps.size(), 1u);
  EXPECT_EQ(r.swaps[0].output_a, 1);
  EXPECT_EQ(r.swaps[0].output_b, 4);
  EXPECT_TRUE(has_line(r, "swap: coils A0.y and A1.y are swapped: output 1 (A0.y) comes back on "
                          "input 16, A1.y's shunt, and output 4 (A1.y) on input 13"));
  EXPECT_TRUE(has_line(r, "coil A0.y (output 1, 7475 Hz): not heard on its shunt, input 13; "
                          "heard on input 16 (shunt of A1.y)"));
  EXPECT_TRUE(has_line(r, "input 13 (shunt of A0.y): heard output 4 (A1.y) at -20.0 dBFS, the "
                          "rig expects output 1 (A0.y)"));
  for (std::size_t k = 0; k < r.outputs.size(); ++k)
    EXPECT_EQ(r.outputs[k].agrees(), k != 1 && k != 4) << k;
}

TEST(WiringCheck, ASilentOutputAndDeadOrQuietInputsAreNamed) {
  const WiringPlan plan = wiring_plan(sim::default_rig(), kChannels);
  Recorder rec({9}, {10});  // S3.x digital zero; S3.y noise only
  const Capture silence = rec.record(0.0, {});
  std::vector<int> wired = as_the_rig_says(plan);
  wired[5] = -1;  // output 5 (A1.z) reaches nothing
  const WiringReport r = analyse_wiring(plan, silence, tones(plan, rec, wired));
  EXPECT_EQ(r.outputs[5].verdict, OutputVerdict::kHeardNowhere);
  EXPECT_TRUE(has_line(r, "coil A1.z (output 5, 7675 Hz): heard nowhere"));
  EXPECT_EQ(r.inputs[9].verdict, InputVerdict::kDigitalZero);
  EXPECT_TRUE(has_line(r, "input 9 (S3.x): silent (digital zero"));
  EXPECT_EQ(r.inputs[10].verdict, InputVerdict::kNoiseOnly);
  EXPECT_TRUE(has_line(r, "input 10 (S3.y): noise only"));
  EXPECT_EQ(r.inputs[17].verdict, InputVerdict::kNoiseOnly);  // A1.z's shunt
  EXPECT_EQ(r.inputs[25].verdict, InputVerdict::kOk);         // unused and silent: as expected
  EXPECT_TRUE(r.swaps.empty());
  EXPECT_FALSE(r.agrees());
  EXPECT_EQ(r.lines().back(), "the wiring disagrees with the rig: 4 findings above");
}

TEST(WiringCheck, ATooShortOrWronglyShapedRecordingIsRefused) {
  const WiringPlan plan = wiring_plan(sim::default_rig(), kChannels);
  Recorder rec;
  const Capture silence = rec.record(0.0, {});
  EXPECT_THROW(analyse_wiring(plan, silence, {}), Error);
  Capture narrow = silence;
  narrow.channels = 24;
  EXPECT_THROW(analyse_wiring(plan, narrow, std::vector<Capture>(6, silence)), Error);
}

}  // namespace
}  // namespace metrack::wiring
