// The structure-aware JSON mutator of the fuzz targets (json_mutator.h), and
// the readers' contract on what it makes: each mutation of the simulator's
// rig.json and of a calibration is a parseable document that parse_rig /
// parse_calibration accept or refuse with a metrack::Error naming the file,
// never anything else. Seeded, so the same 3,000 documents every run.
#include "tests/fuzz/json_mutator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "core/error.h"
#include "core/sim/hardware.h"
#include "io/calibration_json.h"
#include "io/rig_json.h"

namespace metrack::fuzz {
namespace {

int nesting(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    if (c == ']' || c == '}') --depth;
  }
  return deepest;
}

TEST(JsonMutator, MakesTheClassesThatReachedUsersAndKeepsTheTextJson) {
  const std::string rig = io::rig_to_json(sim::default_rig()).dump(2);
  std::mt19937_64 rng(1);
  int extreme = 0, deep = 0, changed = 0;
  for (int i = 0; i < 2000; ++i) {
    std::string text = rig;
    ASSERT_TRUE(mutate_json_structure(text, rng));
    changed += text != nlohmann::json::parse(rig).dump();
    EXPECT_FALSE(nlohmann::json::parse(text, nullptr, false).is_discarded()) << i;
    extreme += text.find("1e+308") != std::string::npos || text.find("5e-324") != std::string::npos;
    deep += nesting(text) > 256;
  }
  EXPECT_GT(extreme, 50);
  EXPECT_GT(deep, 50);
  EXPECT_GT(changed, 1900);
  std::string not_json = "{\"a\": [1, 2";
  EXPECT_FALSE(mutate_json_structure(not_json, rng));
  EXPECT_EQ(not_json, "{\"a\": [1, 2");
}

TEST(JsonMutator, EveryMutatedRigIsAcceptedOrRefusedByName) {
  const std::string rig = io::rig_to_json(sim::default_rig()).dump(2);
  std::mt19937_64 rng(2);
  int refused = 0;
  for (int i = 0; i < 1500; ++i) {
    std::string text = rig;
    // Two mutations in a row reach combinations (an extreme value one level deeper).
    mutate_json_structure(text, rng);
    mutate_json_structure(text, rng);
    try {
      std::vector<std::string> warnings;
      (void)io::parse_rig(text, "mutated-rig.json", &warnings);
    } catch (const Error& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("mutated-rig.json"), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(refused, 750);  // most mutations break a rig; none escapes the contract
}

TEST(JsonMutator, EveryMutatedCalibrationIsAcceptedOrRefusedByName) {
  // A full calibration of the default rig from the fuzz corpus.
  std::ifstream in(std::string(METRACK_FUZZ_CORPUS) + "/calibration/lm-with-fingerprint.json");
  const std::string seed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_NO_THROW((void)io::parse_calibration(seed, "seed.json"));
  std::mt19937_64 rng(3);
  for (int i = 0; i < 500; ++i) {
    std::string text = seed;
    mutate_json_structure(text, rng);
    mutate_json_structure(text, rng);
    try {
      (void)io::parse_calibration(text, "mutated-calibration.json");
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("mutated-calibration.json"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace metrack::fuzz
