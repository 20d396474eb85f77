#include "io/rig_json.h"

#include <fstream>

#include <gtest/gtest.h>

#include "core/sim/hardware.h"
#include "core/units.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using nlohmann::json;

TEST(RigJson, RoundTripKeepsEveryFieldAndUnknownKeys) {
  test::TempDir dir;
  Rig rig = sim::default_rig();
  rig.sensors[2].elements[1].carrier_phase_rad =
      std::vector<double>{-1.5, -1.55, -1.6, -1.57, -1.58, -1.59};
  json doc = rig_to_json(rig);
  doc["lab"] = "gait lab 2";                               // unknown top-level key
  doc["sensors"][1]["elements"][0]["serial"] = "D4-0042";  // unknown nested key
  const Rig parsed = rig_from_json(doc, "test");
  write_rig_file(dir.file("rig.json"), parsed);
  const Rig again = read_rig_file(dir.file("rig.json"));
  std::ifstream in(dir.file("rig.json"));
  const json written = json::parse(in);
  EXPECT_EQ(written["lab"], "gait lab 2");
  EXPECT_EQ(written["sensors"][1]["elements"][0]["serial"], "D4-0042");
  EXPECT_EQ(written["format"], "metrack-rig/1");
  ASSERT_EQ(again.sensors.size(), 4u);
  for (std::size_t s = 0; s < 4; ++s)
    for (std::size_t i = 0; i < 3; ++i) {
      const auto& a = rig.sensors[s].elements[i];
      const auto& b = again.sensors[s].elements[i];
      EXPECT_EQ(a.input_channel, b.input_channel);
      EXPECT_EQ(a.center_frequency_hz, b.center_frequency_hz);
      EXPECT_EQ(a.bandwidth_hz, b.bandwidth_hz);
      EXPECT_EQ(a.gain_db, b.gain_db);
      EXPECT_EQ(a.sensitivity_v_per_t, b.sensitivity_v_per_t);
      EXPECT_EQ(a.carrier_phase_rad.has_value(), b.carrier_phase_rad.has_value());
    }
  const auto& phases = *again.sensors[2].elements[1].carrier_phase_rad;
  EXPECT_NEAR(phases[3], -1.57, 1e-10);
  for (std::size_t a = 0; a < 2; ++a)
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(rig.actuators[a].coils[j].frequency_hz, again.actuators[a].coils[j].frequency_hz);
      EXPECT_EQ(rig.actuators[a].coils[j].current_channel,
                again.actuators[a].coils[j].current_channel);
      EXPECT_EQ(rig.actuators[a].coils[j].moment_per_ampere_m2,
                again.actuators[a].coils[j].moment_per_ampere_m2);
    }
  EXPECT_EQ(again.actuators[1].placement, "left shank");
}

TEST(RigJson, MissingKeyIsNamedWithItsPath) {
  json doc = rig_to_json(sim::default_rig());
  doc["sensors"][1]["elements"][2].erase("input_channel");
  const std::string msg = test::error_message([&] { rig_from_json(doc, "rig.json"); });
  EXPECT_EQ(msg, "rig.json: sensors[1].elements[2].input_channel: missing");
}

TEST(RigJson, ChannelUsedTwiceIsAnError) {
  json doc = rig_to_json(sim::default_rig());
  doc["sensors"][0]["elements"][1]["input_channel"] = 0;
  const std::string msg = test::error_message([&] { rig_from_json(doc, "rig.json"); });
  EXPECT_NE(msg.find("rig.json: sensors[0].elements[1].input_channel: channel 0 already used by "
                     "sensors[0].elements[0].input_channel"),
            std::string::npos)
      << msg;
}

TEST(RigJson, WrongTypesAndFormatAreNamed) {
  json doc = rig_to_json(sim::default_rig());
  doc["actuators"][0]["coils"][1]["frequency_hz"] = "7475";
  EXPECT_NE(test::error_message([&] {
              rig_from_json(doc, "r");
            }).find("actuators[0].coils[1].frequency_hz: expected a number"),
            std::string::npos);
  json other = rig_to_json(sim::default_rig());
  other["format"] = "metrack-rig/9";
  EXPECT_NE(test::error_message([&] { rig_from_json(other, "r"); }).find("format"),
            std::string::npos);
}

// A one-sample frame made `record --device sim` record nothing for 90 s: the
// plausible range starts at 16 samples, and the refusal names the file.
TEST(RigJson, PhysicallyAbsurdValuesAreRefusedNamingTheFile) {
  const struct {
    const char* pointer;
    double value;
    const char* key;
  } cases[] = {
      {"/frame_size", 1, "frame_size"},
      {"/sensors/0/elements/1/bandwidth_hz", 1e-300, "sensors[0].elements[1].bandwidth_hz"},
      {"/actuators/1/coils/0/frequency_hz", 4.9e-324, "actuators[1].coils[0].frequency_hz"},
      {"/shunt_ohm", 1e308, "shunt_ohm"},
      {"/input_full_scale_v", 1e308, "input_full_scale_v"},
      {"/sensors/2/elements/0/sensitivity_v_per_t", 1e308,
       "sensors[2].elements[0].sensitivity_v_per_t"},
  };
  for (const auto& c : cases) {
    json doc = rig_to_json(sim::default_rig());
    if (std::string(c.pointer) == "/frame_size")
      doc["frame_size"] = static_cast<int>(c.value);
    else
      doc[json::json_pointer(c.pointer)] = c.value;
    const std::string msg = test::error_message([&] { parse_rig(doc.dump(), "rig.json"); });
    EXPECT_EQ(msg.rfind(std::string("rig.json: ") + c.key + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find("outside the plausible range"), std::string::npos) << msg;
  }
  json doc = rig_to_json(sim::default_rig());
  doc["sensors"][0]["elements"][0]["carrier_phase_deg"] = {0, 0, 0, 1e308, 0, 0};
  const std::string msg = test::error_message([&] { parse_rig(doc.dump(), "rig.json"); });
  EXPECT_EQ(msg.rfind("rig.json: sensors[0].elements[0].carrier_phase_deg[3]: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("[-720, 720] deg"), std::string::npos) << msg;
}

TEST(RigJson, UnreadableFilesSayWhy) {
  test::TempDir dir;
  EXPECT_NE(test::error_message([&] {
              read_rig_file(dir.file("none.json"));
            }).find("none.json: rig file: no such file"),
            std::string::npos);
  std::ofstream(dir.file("bad.json")) << "{ \"format\": ";
  EXPECT_NE(
      test::error_message([&] { read_rig_file(dir.file("bad.json")); }).find("not valid JSON"),
      std::string::npos);
}

}  // namespace
}  // namespace metrack::io
