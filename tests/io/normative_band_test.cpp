// Normative band files (io/normative_band.h): the built-in bands load with
// their citations and 101-point curves; a file written out and read back
// gives the same band; every refusal names the file and the key.
#include "io/normative_band.h"

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using nlohmann::json;

json source() {
  return {{"citation", "A, B. Title. Journal 2000;1:1"},
          {"population", "n = 10 healthy adults"},
          {"speed", "1 m/s treadmill"},
          {"data_file", "made up for this test"}};
}

json minimal() {
  return {{"format", "metrack-normative-band/1"},
          {"name", "test"},
          {"title", "a test band"},
          {"parameters",
           json::array({{{"parameter", "stride time"}, {"unit", "s"}, {"mean", 1.1},
                         {"sd", 0.07}, {"source", source()}}})},
          {"curves", json::array()}};
}

std::string refusal(const json& doc) {
  try {
    (void)parse_band_file(doc.dump(), "band.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "accepted";
}

TEST(NormativeBandFile, BuiltInBandsLoadWithCitationsAndFullCurves) {
  const std::vector<std::string> names = builtin_band_names();
  ASSERT_NE(std::find(names.begin(), names.end(), "default"), names.end());
  for (const std::string& name : names) {
    const BandFile f = load_band(name);
    EXPECT_EQ(f.band.name, name);
    for (const auto& p : f.band.parameters) EXPECT_FALSE(p.source.citation.empty()) << name;
    for (const auto& c : f.band.curves) {
      EXPECT_EQ(c.mean.size(), 101u) << name;
      EXPECT_EQ(c.sd.size(), 101u) << name;
      EXPECT_FALSE(c.source.citation.empty());
    }
  }
  // The default: Terrier & Deriaz's stride timing and Schwartz's knee flexion.
  const BandFile d = load_band("default");
  const auto* stride = d.band.parameter("stride time", "s");
  ASSERT_NE(stride, nullptr);
  EXPECT_DOUBLE_EQ(stride->mean, 1.10);
  EXPECT_DOUBLE_EQ(stride->sd, 0.07);
  const auto* cv = d.band.parameter("stride time CV", "%");
  ASSERT_NE(cv, nullptr);
  EXPECT_DOUBLE_EQ(cv->mean, 3.03);
  EXPECT_DOUBLE_EQ(cv->sd, 1.44);
  // Cadence: the stride-time band's limits carried over (120 / stride time).
  const auto* cad = d.band.parameter("cadence", "steps/min");
  ASSERT_NE(cad, nullptr);
  EXPECT_NEAR(cad->low(), 120 / 1.17, 0.002);
  EXPECT_NEAR(cad->high(), 120 / 1.03, 0.002);
  const auto* knee = d.band.curve("knee flexion");
  ASSERT_NE(knee, nullptr);
  EXPECT_NE(knee->source.citation.find("Schwartz"), std::string::npos);
  // A healthy knee: nearly straight at foot contact, about 60 degrees in swing.
  const auto peak = std::max_element(knee->mean.begin(), knee->mean.end());
  EXPECT_GT(*peak, 50.0);
  EXPECT_LT(*peak, 70.0);
  EXPECT_GT(peak - knee->mean.begin(), 60);
  EXPECT_LT(peak - knee->mean.begin(), 80);
}

TEST(NormativeBandFile, TheSchwartzCurveKeepsThePublishedPointsVerbatim) {
  // The source file's even points come back unchanged after resampling.
  const std::string text = [] {
    const BandFile f = load_band("schwartz2008-free");
    return f.band.name;
  }();
  EXPECT_EQ(text, "schwartz2008-free");
  std::ifstream in(std::string(METRACK_SOURCE_DIR) + "/resources/normative/schwartz2008-free.json");
  const json doc = json::parse(in);
  const json& c = doc["curves"][0];
  const BandFile f = load_band("schwartz2008-free");
  const auto* knee = f.band.curve("knee flexion");
  ASSERT_NE(knee, nullptr);
  for (std::size_t i = 0; i < c["percent"].size(); ++i) {
    const auto k = static_cast<std::size_t>(c["percent"][i].get<double>());
    EXPECT_DOUBLE_EQ(knee->mean[k], c["mean"][i].get<double>()) << k;
    EXPECT_DOUBLE_EQ(knee->sd[k], c["sd"][i].get<double>()) << k;
  }
}

TEST(NormativeBandFile, AFileRoundTripsAndLoadsByPath) {
  const test::TempDir dir;
  json doc = minimal();
  json pct = json::array(), mean = json::array(), sd = json::array();
  for (int k = 0; k <= 100; k += 25) pct.push_back(k), mean.push_back(k / 2.0), sd.push_back(3);
  doc["curves"] = json::array({{{"curve", "knee flexion"}, {"unit", "deg"}, {"percent", pct},
                                {"mean", mean}, {"sd", sd}, {"source", source()}}});
  doc["parameters"][0]["mdc"] = {{"value", 0.05}, {"source", source()}};
  const std::string path = dir.file("mine.json");
  std::ofstream(path) << doc.dump(1);
  const BandFile f = load_band(path);
  EXPECT_EQ(f.band.name, "test");
  ASSERT_EQ(f.band.parameters.size(), 1u);
  EXPECT_EQ(f.band.parameters[0].source.population, "n = 10 healthy adults");
  ASSERT_EQ(f.band.curves.size(), 1u);
  for (int k = 0; k <= 100; ++k) EXPECT_NEAR(f.band.curves[0].mean[static_cast<std::size_t>(k)], k / 2.0, 1e-12);
  const ParameterMdc* m = find_mdc(f, "stride time", "s");
  ASSERT_NE(m, nullptr);
  EXPECT_DOUBLE_EQ(m->value, 0.05);
  EXPECT_EQ(find_mdc(f, "cadence", "steps/min"), nullptr);
}

TEST(NormativeBandFile, RefusesWithTheFileAndTheKey) {
  json d = minimal();
  d["format"] = "other/1";
  EXPECT_NE(refusal(d).find("band.json: format"), std::string::npos) << refusal(d);
  d = minimal();
  d["parameters"][0]["source"].erase("citation");
  EXPECT_NE(refusal(d).find("citation"), std::string::npos) << refusal(d);
  d = minimal();
  d["parameters"][0]["source"]["data_file"] = " ";
  EXPECT_NE(refusal(d).find("parameters[0].source.data_file: empty"), std::string::npos)
      << refusal(d);
  d = minimal();
  d["parameters"][0]["parameter"] = "walking speed";
  EXPECT_NE(refusal(d).find("no gait parameter a band may hold"), std::string::npos);
  d = minimal();
  d["parameters"][0]["unit"] = "ms";
  EXPECT_NE(refusal(d).find("parameters[0]"), std::string::npos);
  d = minimal();
  d["parameters"][0]["mean"] = 110.0;  // milliseconds written as seconds
  EXPECT_NE(refusal(d).find("outside the plausible range of stride_time_s"), std::string::npos)
      << refusal(d);
  d = minimal();
  d["parameters"][0]["sd"] = -0.01;
  EXPECT_NE(refusal(d).find("parameters[0].sd"), std::string::npos) << refusal(d);
  d = minimal();
  d["parameters"].push_back(d["parameters"][0]);
  EXPECT_NE(refusal(d).find("has a band already"), std::string::npos);
  d = minimal();
  d["parameters"] = json::array();
  EXPECT_NE(refusal(d).find("no parameter and no curve"), std::string::npos);
  d = minimal();
  d["curves"] = json::array({{{"curve", "knee flexion"}, {"unit", "deg"},
                              {"percent", {0, 60, 50, 100}}, {"mean", {0, 1, 2, 3}},
                              {"sd", {1, 1, 1, 1}}, {"source", source()}}});
  EXPECT_NE(refusal(d).find("curves[0].percent"), std::string::npos) << refusal(d);
  d["curves"][0]["percent"] = {0, 50, 100};
  EXPECT_NE(refusal(d).find("one of each per point"), std::string::npos) << refusal(d);
  d["curves"][0]["percent"] = {0, 33, 66, 100};
  d["curves"][0]["mean"] = {0, 1, 300, 3};
  EXPECT_NE(refusal(d).find("knee_flexion_deg"), std::string::npos) << refusal(d);
  d = minimal();
  d["parameters"][0]["mdc"] = {{"value", 0.0}, {"source", source()}};
  EXPECT_NE(refusal(d).find("mdc.value"), std::string::npos) << refusal(d);
  // Includes: built-in bands only, one level.
  json inc = {{"format", "metrack-normative-band/1"}, {"name", "x"}, {"title", "x"},
              {"include", {"no-such-band"}}};
  EXPECT_NE(refusal(inc).find("no built-in band"), std::string::npos) << refusal(inc);
  inc["include"] = {"default"};
  EXPECT_NE(refusal(inc).find("may not include again"), std::string::npos) << refusal(inc);
  inc["include"] = {"terrier2011-treadmill", "terrier2011-treadmill"};
  EXPECT_NE(refusal(inc).find("has a band already"), std::string::npos) << refusal(inc);
  // A name that is neither built in nor a .json file lists the built-in names.
  try {
    (void)load_band("adults");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("schwartz2008-free"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)parse_band_file("{not json", "band.json"), Error);
}

}  // namespace
}  // namespace metrack::io
