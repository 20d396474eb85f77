// JSON nesting depth (io/json_reader.h): every JSON text metrack parses is
// refused, by name, when it nests deeper than kMaxJsonDepth, before the
// recursive parser could overflow the stack.
#include "io/json_reader.h"

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/sim/hardware.h"
#include "io/calibration_json.h"
#include "io/rig_json.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

std::string nested_arrays(int depth) {
  return std::string(static_cast<std::size_t>(depth), '[') +
         std::string(static_cast<std::size_t>(depth), ']');
}

std::string nested_objects(int depth) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += "{\"a\":";
  s += "1";
  s += std::string(static_cast<std::size_t>(depth), '}');
  return s;
}

std::string depth_message(int depth) {
  return "x.json: nested deeper than " + std::to_string(kMaxJsonDepth) + " levels";
}

TEST(JsonDepth, TheBoundIsTheDocumented256) {
  EXPECT_EQ(kMaxJsonDepth, 256);
}

TEST(JsonDepth, HundredThousandLevelsAreRefusedByNameWithoutACrash) {
  for (const std::string& text : {nested_arrays(100000), nested_objects(100000)}) {
    const std::string msg = test::error_message([&] { parse_json_text(text, "x.json"); });
    EXPECT_EQ(msg.rfind(depth_message(100000), 0), 0u) << msg.substr(0, 200);
  }
}

TEST(JsonDepth, TheBoundIsAcceptedOneMoreIsRefused) {
  EXPECT_NO_THROW(parse_json_text(nested_arrays(kMaxJsonDepth), "x.json"));
  EXPECT_NO_THROW(parse_json_text(nested_objects(kMaxJsonDepth), "x.json"));
  for (int depth : {kMaxJsonDepth + 1, 1000}) {
    for (const std::string& text : {nested_arrays(depth), nested_objects(depth)}) {
      const std::string msg = test::error_message([&] { parse_json_text(text, "x.json"); });
      EXPECT_EQ(msg.rfind(depth_message(depth), 0), 0u) << depth << ": " << msg.substr(0, 200);
    }
  }
}

TEST(JsonDepth, BracketsInsideStringsDoNotCount) {
  // Escaped quotes do not end a string either.
  const std::string text =
      "{\"note\": \"\\\"" + std::string(1000, '[') + std::string(1000, '{') + "\", \"b\": [1]}";
  const auto doc = parse_json_text(text, "x.json");
  EXPECT_EQ(doc["b"][0], 1);
}

TEST(JsonDepth, RigAndCalibrationFilesRefuseADeepValueNamingTheFile) {
  test::TempDir dir;
  std::string rig = rig_text(sim::default_rig());
  rig.insert(rig.find('{') + 1, "\"lab\": " + nested_arrays(100000) + ",");
  std::ofstream(dir.file("rig.json")) << rig;
  std::string msg = test::error_message([&] { read_rig_file(dir.file("rig.json")); });
  EXPECT_EQ(msg.rfind(dir.file("rig.json") + ": nested deeper than 256 levels", 0), 0u) << msg;

  CalibrationFile f;
  f.pairs["A0-S0"] = PairCalibrationRecord{};
  std::string cal = calibration_text(f);
  cal.insert(cal.find('{') + 1, "\"notes\": " + nested_objects(100000) + ",");
  std::ofstream(dir.file("cal.json")) << cal;
  msg = test::error_message([&] { read_calibration_file(dir.file("cal.json")); });
  EXPECT_EQ(msg.rfind(dir.file("cal.json") + ": nested deeper than 256 levels", 0), 0u) << msg;
}

}  // namespace
}  // namespace metrack::io
