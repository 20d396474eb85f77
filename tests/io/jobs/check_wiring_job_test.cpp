// The wiring check on the simulated rig: with the simulator's own rig every coil comes back on
// its shunt and every sensor element hears coils; a rig file with two coils' shunt inputs
// crossed gives exactly that swap; the report's JSON carries the same numbers; a stop request
// ends the check.
#include "io/jobs/check_wiring.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <stop_token>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/sim/hardware.h"
#include "io/device/sim_device.h"
#include "io/rig_json.h"
#include "io/simulate_options.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

CheckWiringOptions sim_options(const std::string& rig_path = {}) {
  CheckWiringOptions o;
  o.source.kind = SourceKind::kSimulated;
  o.source.rig_path = rig_path;
  return o;
}

Rig simulated_rig() {
  SimDeviceOptions d;
  d.simulation = simulation_config(SimulateOptions{});
  return SimDevice(d).rig();
}

TEST(CheckWiringJob, TheSimulatedRigAgreesWithItsOwnRig) {
  const CheckWiringResult r = check_wiring(sim_options(), {});
  ASSERT_FALSE(r.cancelled);
  EXPECT_EQ(r.device, "sim");
  EXPECT_TRUE(r.agrees()) << r.report.lines().back();
  const Rig rig = simulated_rig();
  ASSERT_EQ(r.report.outputs.size(), static_cast<std::size_t>(rig.coil_count()));
  for (const auto& o : r.report.outputs) {
    EXPECT_EQ(o.verdict, wiring::OutputVerdict::kAsTheRigSays) << o.probe.coil_name;
    EXPECT_EQ(o.loudest_wired_input, o.probe.shunt_input);
  }
  for (const auto& in : r.report.inputs)
    if (in.input.role == wiring::InputRole::kSensor)
      EXPECT_FALSE(in.heard.empty()) << in.input.name << " hears no coil";
  EXPECT_TRUE(r.report.swaps.empty());
}

TEST(CheckWiringJob, TwoCrossedShuntsInTheRigFileAreFoundAsASwap) {
  test::TempDir dir;
  Rig rig = simulated_rig();
  std::swap(rig.actuators[0].coils[2].current_channel, rig.actuators[1].coils[0].current_channel);
  const std::string path = dir.file("crossed.json");
  write_rig_file(path, rig);
  const CheckWiringResult r = check_wiring(sim_options(path), {});
  EXPECT_FALSE(r.agrees());
  ASSERT_EQ(r.report.swaps.size(), 1u);
  EXPECT_EQ(r.report.outputs[static_cast<std::size_t>(r.report.swaps[0].output_a)].probe.coil_name,
            "A0.z");
  EXPECT_EQ(r.report.outputs[static_cast<std::size_t>(r.report.swaps[0].output_b)].probe.coil_name,
            "A1.x");
  for (const auto& o : r.report.outputs)
    EXPECT_EQ(o.agrees(), o.probe.coil_name != "A0.z" && o.probe.coil_name != "A1.x")
        << o.probe.coil_name;
}

TEST(CheckWiringJob, TheSameSeedGivesTheSameNumbersAndTheJsonCarriesThem) {
  const CheckWiringResult a = check_wiring(sim_options(), {});
  const CheckWiringResult b = check_wiring(sim_options(), {});
  ASSERT_EQ(a.report.outputs.size(), b.report.outputs.size());
  for (std::size_t k = 0; k < a.report.outputs.size(); ++k)
    EXPECT_EQ(a.report.outputs[k].level_dbfs, b.report.outputs[k].level_dbfs) << k;
  const auto doc = nlohmann::json::parse(wiring_report_json(a));
  EXPECT_EQ(doc["format"], "metrack-wiring-report/1");
  EXPECT_TRUE(doc["agrees"].get<bool>());
  const auto& o0 = doc["outputs"][0];
  const int shunt = o0["shunt_input"].get<int>();
  EXPECT_NEAR(o0["level_dbfs"][static_cast<std::size_t>(shunt)].get<double>(),
              a.report.outputs[0].level_dbfs[static_cast<std::size_t>(shunt)], 0.005);
  EXPECT_EQ(doc["lines"].size(), a.report.lines().size());
}

TEST(CheckWiringJob, AStopRequestEndsTheCheckAsCancelled) {
  std::stop_source stop;
  stop.request_stop();
  const CheckWiringResult r = check_wiring(sim_options(), JobContext(stop.get_token(), {}));
  EXPECT_TRUE(r.cancelled);
  EXPECT_FALSE(r.agrees());
}

TEST(CheckWiringJob, AReplayAndAnAudioInterfaceWithoutARigAreRefusedByName) {
  CheckWiringOptions o;
  o.source.kind = SourceKind::kReplay;
  o.source.replay_path = "x.h5";
  try {
    check_wiring(o, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a replay"), std::string::npos) << e.what();
  }
  o.source.kind = SourceKind::kAudioInterface;
  try {
    check_wiring(o, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("needs --rig"), std::string::npos) << e.what();
  }
}

TEST(CheckWiringJob, ARigNeedingMoreInputsThanTheSimulatorHasIsRefusedNamingTheChannel) {
  test::TempDir dir;
  Rig rig = simulated_rig();
  rig.sensors[3].elements[2].input_channel = 30;
  const std::string path = dir.file("wide.json");
  write_rig_file(path, rig);
  try {
    check_wiring(sim_options(path), {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("input 30 requested by sensor element S3.z, the device "
                                         "has 18"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace metrack::io
