// The wiring check through PortAudio and a private PulseAudio server with a 24-channel null sink
// (tests/support/pulse_loopback.sh): what is played on output k comes back on input k of the
// sink's monitor. A rig whose six coils have their shunts on inputs 0-5 matches that wiring; the
// same rig with two shunt inputs crossed must be found as that swap. The sensor elements (inputs
// 6-11) hear nothing through a loopback, so they are not judged (--coils-only).
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>

#include "core/rig.h"
#include "core/sim/hardware.h"
#include "io/device/portaudio_backend.h"
#include "io/jobs/check_wiring.h"
#include "io/rig_json.h"
#include "tests/io/device/pulse_server.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

Rig loopback_rig() {
  Rig rig = sim::default_rig();
  rig.actuators.resize(2);
  rig.sensors.resize(2);
  for (int a = 0; a < 2; ++a) {
    rig.actuators[a].drive_rms_v = 0.5;  // a 0.71 peak: the -20 dBFS tone is below it
    for (int j = 0; j < 3; ++j) {
      rig.actuators[a].coils[j].output_channel = 3 * a + j;
      rig.actuators[a].coils[j].current_channel = 3 * a + j;
    }
  }
  for (int s = 0; s < 2; ++s)
    for (int i = 0; i < 3; ++i) rig.sensors[s].elements[i].input_channel = 6 + 3 * s + i;
  validate_rig(rig);
  return rig;
}

class WiringLoopback : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<test::PulseLoopbackServer>(24);
    if (server_->unavailable()) GTEST_SKIP() << server_->problem();
    ASSERT_TRUE(server_->running()) << server_->problem();
    // This program links PortAudio (metrack_io): the check opens it directly.
    use_portaudio_backend(linked_portaudio_backend());
  }
  void TearDown() override { server_.reset(); }

  CheckWiringResult check(const Rig& rig) {
    const std::string path = dir_.file("rig-" + std::to_string(++runs_) + ".json");
    write_rig_file(path, rig);
    CheckWiringOptions o;
    o.source.kind = SourceKind::kAudioInterface;
    o.source.host_api = "ALSA";
    o.source.device_name = "pulse";
    o.source.rig_path = path;
    o.coils_only = true;
    return check_wiring(o, {});
  }

  std::unique_ptr<test::PulseLoopbackServer> server_;
  test::TempDir dir_;
  int runs_ = 0;
};

TEST_F(WiringLoopback, ARigThatMatchesTheLoopbackAgrees) {
  const CheckWiringResult r = check(loopback_rig());
  EXPECT_EQ(r.device, "portaudio:pulse");
  for (const auto& line : r.report.lines()) std::printf("  %s\n", line.c_str());
  EXPECT_TRUE(r.agrees());
  for (const auto& o : r.report.outputs) {
    EXPECT_EQ(o.verdict, wiring::OutputVerdict::kAsTheRigSays) << o.probe.coil_name;
    // Unity gain through the null sink: the level played is the level heard (float32 on both
    // sides; 0.01 dB is the loudest window's quarter-hop offset at most).
    EXPECT_NEAR(o.level_dbfs[static_cast<std::size_t>(o.probe.shunt_input)], -20.0, 0.05)
        << o.probe.coil_name;
    EXPECT_EQ(o.heard, std::vector<int>{o.probe.shunt_input}) << o.probe.coil_name;
  }
  for (int i = 6; i < 12; ++i)
    EXPECT_EQ(r.report.inputs[static_cast<std::size_t>(i)].verdict,
              wiring::InputVerdict::kDigitalZero)
        << i;
}

TEST_F(WiringLoopback, TwoCrossedShuntsAreFoundAsASwap) {
  Rig rig = loopback_rig();
  std::swap(rig.actuators[0].coils[1].current_channel, rig.actuators[1].coils[0].current_channel);
  const CheckWiringResult r = check(rig);
  for (const auto& line : r.report.lines()) std::printf("  %s\n", line.c_str());
  EXPECT_FALSE(r.agrees());
  ASSERT_EQ(r.report.swaps.size(), 1u);
  EXPECT_EQ(r.report.outputs[static_cast<std::size_t>(r.report.swaps[0].output_a)].probe.coil_name,
            "A0.y");
  EXPECT_EQ(r.report.outputs[static_cast<std::size_t>(r.report.swaps[0].output_b)].probe.coil_name,
            "A1.x");
  const auto lines = r.report.lines();
  bool named = false;
  for (const auto& l : lines)
    named = named || l.find("swap: coils A0.y and A1.x are swapped") != std::string::npos;
  EXPECT_TRUE(named);
}

}  // namespace
}  // namespace metrack::io
