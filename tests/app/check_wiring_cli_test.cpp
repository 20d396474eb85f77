// `metrack check-wiring` and `metrack devices --rig` as a user runs them: on the simulated rig
// (its own rig agrees; a rig file with two shunts crossed gives the swap and exit status 1; the
// JSON report; --out never replaces a file), and through PortAudio and a private PulseAudio
// server (a matching loopback rig exits 0; devices --rig names a channel the device lacks and,
// given the wiring report, the channels measured silent).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <iterator>
#include <string>
#include <utility>

#include "core/rig.h"
#include "core/sim/hardware.h"
#include "io/device/sim_device.h"
#include "io/rig_json.h"
#include "io/simulate_options.h"
#include "tests/io/device/pulse_server.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::test::run;
using metrack::test::TempDir;

metrack::Rig simulated_rig() {
  metrack::io::SimDeviceOptions d;
  d.simulation = metrack::io::simulation_config(metrack::io::SimulateOptions{});
  return metrack::io::SimDevice(d).rig();
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(WiringCli, TheSimulatedRigAgreesAndExitsZero) {
  const auto r = run("check-wiring --device sim");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("coil A0.x (output 0, 7425 Hz): heard on input 12 (its shunt, as the "
                          "rig says)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("the wiring agrees with the rig"), std::string::npos) << r.output;
}

TEST(WiringCli, CrossedShuntsAreASwapWithExitStatusOneAndTheReportIsNeverReplaced) {
  TempDir dir;
  metrack::Rig rig = simulated_rig();
  std::swap(rig.actuators[0].coils[0].current_channel, rig.actuators[0].coils[1].current_channel);
  const std::string rig_path = dir.file("crossed.json");
  metrack::io::write_rig_file(rig_path, rig);
  const std::string out = dir.file("wiring.json");
  const auto r = run("check-wiring --device sim --rig " + rig_path + " --json --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  // stdout's JSON, between stderr's progress and "wrote" lines.
  const std::string json_text =
      r.output.substr(r.output.find('{'), r.output.rfind('}') - r.output.find('{') + 1);
  const auto doc = nlohmann::json::parse(json_text);
  ASSERT_EQ(doc["swaps"].size(), 1u) << json_text;
  EXPECT_EQ(doc["swaps"][0]["coils"], nlohmann::json({"A0.x", "A0.y"}));
  EXPECT_FALSE(doc["agrees"].get<bool>());
  EXPECT_EQ(nlohmann::json::parse(slurp(out)), doc);

  const auto again = run("check-wiring --device sim --rig " + rig_path + " --out " + out);
  EXPECT_EQ(again.exit_code, 1) << again.output;
  EXPECT_NE(again.output.find(out), std::string::npos) << again.output;
  EXPECT_EQ(nlohmann::json::parse(slurp(out)), doc);  // untouched

  const auto words = run("check-wiring --device sim --rig " + rig_path);
  EXPECT_NE(words.output.find("swap: coils A0.x and A0.y are swapped"), std::string::npos)
      << words.output;
}

TEST(WiringCli, OptionsThatDoNotApplyAreRefusedByName) {
  const auto replay = run("check-wiring --device replay:x.h5");
  EXPECT_EQ(replay.exit_code, 1);
  EXPECT_NE(replay.output.find("not a replay"), std::string::npos) << replay.output;
  const auto latency = run("check-wiring --device sim --latency 0.2");
  EXPECT_EQ(latency.exit_code, 1);
  EXPECT_NE(latency.output.find("--latency applies to an audio interface"), std::string::npos)
      << latency.output;
  const auto wiring = run("devices --wiring w.json");
  EXPECT_EQ(wiring.exit_code, 1);
  EXPECT_NE(wiring.output.find("--wiring needs --rig"), std::string::npos) << wiring.output;
}

class PulseWiringCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (server_.unavailable()) GTEST_SKIP() << server_.problem();
    ASSERT_TRUE(server_.running()) << server_.problem();
  }
  metrack::test::PulseLoopbackServer server_{24};
  TempDir dir;
};

// Six coils whose shunts sit where the null sink's monitor returns their outputs (0-5).
metrack::Rig loopback_rig() {
  metrack::Rig rig = metrack::sim::default_rig();
  rig.actuators.resize(2);
  rig.sensors.resize(2);
  for (int a = 0; a < 2; ++a) {
    rig.actuators[a].drive_rms_v = 0.5;
    for (int j = 0; j < 3; ++j) {
      rig.actuators[a].coils[j].output_channel = 3 * a + j;
      rig.actuators[a].coils[j].current_channel = 3 * a + j;
    }
  }
  for (int s = 0; s < 2; ++s)
    for (int i = 0; i < 3; ++i) rig.sensors[s].elements[i].input_channel = 6 + 3 * s + i;
  metrack::validate_rig(rig);
  return rig;
}

TEST_F(PulseWiringCli, ALoopbackRigAgreesAndDevicesNamesTheSilentSensorInputs) {
  const std::string rig_path = dir.file("loopback.json");
  metrack::io::write_rig_file(rig_path, loopback_rig());
  const std::string report = dir.file("wiring.json");
  const auto r = run("check-wiring --device portaudio:pulse --host-api ALSA --rig " + rig_path +
                     " --coils-only --out " + report);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("coil A1.z (output 5, 7675 Hz): heard on input 5 (its shunt, as the "
                          "rig says) at -20.0 dBFS"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("input 6 (S0.x): silent (digital zero"), std::string::npos) << r.output;

  const auto d = run("devices --rig " + rig_path + " --device portaudio:pulse --host-api ALSA "
                     "--wiring " + report);
  EXPECT_EQ(d.exit_code, 1) << d.output;  // six sensor inputs measured silent
  EXPECT_NE(d.output.find("measured silent by " + report + ": input 6 (S0.x): silent (digital "
                          "zero"),
            std::string::npos)
      << d.output;
  EXPECT_EQ(d.output.find("missing:"), std::string::npos) << d.output;
  const auto clean = run("devices --rig " + rig_path + " --device portaudio:pulse --host-api ALSA");
  EXPECT_EQ(clean.exit_code, 0) << clean.output;
  EXPECT_NE(clean.output.find("the device has every channel the rig names"), std::string::npos)
      << clean.output;
}

TEST_F(PulseWiringCli, DevicesNamesAnOutputTheDeviceLacksAndTheCoilThatWantsIt) {
  metrack::Rig rig = loopback_rig();
  rig.actuators[1].coils[1].output_channel = 40;
  const std::string rig_path = dir.file("wide.json");
  metrack::io::write_rig_file(rig_path, rig);
  const auto d = run("devices --rig " + rig_path + " --device portaudio:pulse --host-api ALSA");
  EXPECT_EQ(d.exit_code, 1) << d.output;
  EXPECT_NE(d.output.find("missing: output 40 requested by coil A1.y, the device has "),
            std::string::npos)
      << d.output;
  const auto w = run("check-wiring --device portaudio:pulse --host-api ALSA --rig " + rig_path);
  EXPECT_EQ(w.exit_code, 1) << w.output;
  EXPECT_NE(w.output.find("output 40 requested by coil A1.y"), std::string::npos) << w.output;
}

}  // namespace
