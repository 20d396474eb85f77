// Calibration JSON (io/calibration_json.h): strict reading, the rig
// fingerprint, and what a run applies (resolve_calibration).
#include "io/calibration_json.h"

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/rig.h"
#include "core/sim/hardware.h"
#include "io/rig_json.h"
#include "io/session_h5/calibration_set.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

// A valid file of one pair, as calibrate writes it.
nlohmann::json valid_calibration() {
  CalibrationFile f;
  f.method = "lm";
  f.training = {"walk1.wav"};
  PairCalibrationRecord r;
  r.train_samples = 1000;
  f.pairs["A0-S0"] = r;
  return nlohmann::json::parse(calibration_text(f));
}

std::string parse_error(const nlohmann::json& doc) {
  return test::error_message([&] { parse_calibration(doc.dump(), "cal.json"); });
}

TEST(CalibrationJson, RoundTripKeepsWeightsPhasesAndFingerprint) {
  CalibrationFile f;
  f.rig_fingerprint = rig_fingerprint(sim::default_rig());
  PairCalibrationRecord r;
  for (int k = 0; k < 27; ++k) r.calibration.weights[k] = 1.0 / (k + 3);
  r.calibration.phase_rad(1, 2) = 0.123456789;
  f.pairs["A1-S3"] = r;
  const CalibrationFile back = parse_calibration(calibration_text(f), "x");
  EXPECT_EQ(back.rig_fingerprint, f.rig_fingerprint);
  ASSERT_EQ(back.pairs.count("A1-S3"), 1u);
  EXPECT_EQ(back.pairs.at("A1-S3").calibration.weights, r.calibration.weights);
  EXPECT_NEAR(back.pairs.at("A1-S3").calibration.phase_rad(1, 2), 0.123456789, 1e-15);
}

// The orientation calibration's map: written as version 2 only where a pair has one (a file
// without stays version 1, readable by earlier versions), read back exactly; version 1 files
// still read; a map that erases part of the field is refused by key.
TEST(CalibrationJson, PoseMapsRoundTripAsVersionTwoAndVersionOneStillReads) {
  CalibrationFile f;
  PairCalibrationRecord r;
  calibration::PoseMap map;
  map.left << 1.01, 0.02, -0.03, 0.0, 0.97, 0.01, 0.05, -0.02, 1.04;
  map.right << 0.99, 0.0, 0.01, -0.02, 1.02, 0.0, 0.0, 0.03, 0.98;
  map.left(0, 0) = 1.0 / 3.0;  // a number with all its digits
  r.calibration.pose_map = map;
  r.pose_train_samples = 2809;
  r.pose_rms_before = 0.07;
  r.pose_rms_after = 0.02;
  f.pairs["A0-S1"] = r;
  f.pairs["A1-S0"] = PairCalibrationRecord{};
  const std::string text = calibration_text(f);
  EXPECT_EQ(nlohmann::json::parse(text)["format"], "metrack-calibration/2");
  const CalibrationFile back = parse_calibration(text, "x");
  ASSERT_TRUE(back.pairs.at("A0-S1").calibration.pose_map.has_value());
  EXPECT_EQ(back.pairs.at("A0-S1").calibration.pose_map->left, map.left);
  EXPECT_EQ(back.pairs.at("A0-S1").calibration.pose_map->right, map.right);
  EXPECT_EQ(back.pairs.at("A0-S1").pose_train_samples, 2809u);
  EXPECT_DOUBLE_EQ(back.pairs.at("A0-S1").pose_rms_after, 0.02);
  EXPECT_FALSE(back.pairs.at("A1-S0").calibration.pose_map.has_value());
  // Without a pose map: version 1, as before.
  const nlohmann::json v1 = valid_calibration();
  EXPECT_EQ(v1["format"], "metrack-calibration/1");
  EXPECT_FALSE(parse_calibration(v1.dump(), "v1.json").pairs.at("A0-S0").calibration.pose_map.has_value());
  // A singular side is refused, naming it.
  nlohmann::json bad = nlohmann::json::parse(text);
  bad["pairs"]["A0-S1"]["pose_map"]["right"] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 0}};
  const std::string msg = parse_error(bad);
  EXPECT_NE(msg.find("pairs.A0-S1.pose_map.right"), std::string::npos) << msg;
  EXPECT_NE(msg.find("erases part of the field"), std::string::npos) << msg;
  bad["format"] = "metrack-calibration/3";
  EXPECT_NE(parse_error(bad).find("metrack-calibration/3"), std::string::npos);
}

// Issue 13: the estimator a calibration was trained with travels with it;
// files of metrack 0.2 (no key) were trained with the paper's; anything else
// is named.
TEST(CalibrationJson, TheEstimatorRoundTripsAndDefaultsToThePapers) {
  CalibrationFile f;
  f.estimator = "precise";
  f.pairs["A0-S0"] = PairCalibrationRecord{};
  EXPECT_EQ(parse_calibration(calibration_text(f), "x").estimator, "precise");
  nlohmann::json old = valid_calibration();
  EXPECT_EQ(old["estimator"], "paper");  // written explicitly
  old.erase("estimator");
  EXPECT_EQ(parse_calibration(old.dump(), "old.json").estimator, "paper");
  old["estimator"] = "smooth";
  const std::string msg = parse_error(old);
  EXPECT_NE(msg.find("estimator"), std::string::npos) << msg;
  EXPECT_NE(msg.find("smooth"), std::string::npos) << msg;
}

// Issue 9: an empty file was taken as "no calibration".
TEST(CalibrationJson, EmptyOrBlankFilesAreErrorsNamingTheFile) {
  for (const char* text : {"", "  \n", "{}", "[]", "null"}) {
    const std::string msg = test::error_message([&] { parse_calibration(text, "cal.json"); });
    EXPECT_EQ(msg.rfind("cal.json: ", 0), 0u) << "\"" << text << "\": " << msg;
  }
}

// Issue 9: wrong types gave a bare "[json.exception.type_error.302]".
TEST(CalibrationJson, AKnownKeyOfTheWrongTypeIsNamed) {
  const struct {
    const char* pointer;
    nlohmann::json value;
    const char* key;
  } cases[] = {
      {"/pairs/A0-S0/train_mae_m/before", "x", "pairs.A0-S0.train_mae_m.before"},
      {"/pairs/A0-S0/train_mae_m", 3, "pairs.A0-S0.train_mae_m"},
      {"/pairs/A0-S0/train_samples", -5, "pairs.A0-S0.train_samples"},
      {"/pairs/A0-S0/train_samples", 1.5, "pairs.A0-S0.train_samples"},
      {"/pairs/A0-S0/iterations", "many", "pairs.A0-S0.iterations"},
      {"/pairs/A0-S0/stop_reason", 7, "pairs.A0-S0.stop_reason"},
      {"/pairs/A0-S0/weights/4", "1", "pairs.A0-S0.weights[4]"},
      {"/pairs/A0-S0/phase_deg/2/1", nullptr, "pairs.A0-S0.phase_deg[2][1]"},
      {"/max_distance_m", "0.6", "max_distance_m"},
      {"/max_distance_m", -1, "max_distance_m"},
      {"/method", 1, "method"},
      {"/training", "walk1.wav", "training"},
      {"/rig_fingerprint", 12, "rig_fingerprint"},
      {"/pairs", nlohmann::json::object(), "pairs"},
      {"/pairs/A0-S0", 1, "pairs.A0-S0"},
  };
  for (const auto& c : cases) {
    nlohmann::json doc = valid_calibration();
    doc[nlohmann::json::json_pointer(c.pointer)] = c.value;
    const std::string msg = parse_error(doc);
    EXPECT_EQ(msg.rfind(std::string("cal.json: ") + c.key + ":", 0), 0u)
        << c.pointer << ": " << msg;
    EXPECT_EQ(msg.find("json.exception"), std::string::npos) << msg;
  }
  EXPECT_NO_THROW(parse_calibration(valid_calibration().dump(), "cal.json"));
}

// 27 weights of 0, 1e-300 or 1e300 sent the pair to n/a with exit 0: each
// weight lies in the plausible range, and no coil's block may erase the field.
TEST(CalibrationJson, WeightsThatEraseOrBlowUpTheFieldAreRefused) {
  for (double v : {0.0, 1e-300, 1e300}) {
    nlohmann::json doc = valid_calibration();
    doc["pairs"]["A0-S0"]["weights"] = std::vector<double>(27, v);
    const std::string msg = parse_error(doc);
    EXPECT_EQ(msg.rfind("cal.json: pairs.A0-S0.weights", 0), 0u) << v << ": " << msg;
  }
  {  // out of range: named with its index and the range
    nlohmann::json doc = valid_calibration();
    doc["pairs"]["A0-S0"]["weights"][13] = 1e300;
    const std::string msg = parse_error(doc);
    EXPECT_EQ(msg.rfind("cal.json: pairs.A0-S0.weights[13]: 1e+300 is outside", 0), 0u) << msg;
    EXPECT_NE(msg.find("[-1000, 1000]"), std::string::npos) << msg;
  }
  {  // a tiny scale of the identity keeps directions but shrinks the field 1e6x
    nlohmann::json doc = valid_calibration();
    for (int k = 0; k < 27; ++k) doc["pairs"]["A0-S0"]["weights"][k] = k % 4 == 0 ? 1e-6 : 0.0;
    EXPECT_NE(parse_error(doc).find("largest singular value"), std::string::npos)
        << parse_error(doc);
  }
  {  // only one coil's block erased: named
    nlohmann::json doc = valid_calibration();
    for (int k = 18; k < 27; ++k) doc["pairs"]["A0-S0"]["weights"][k] = 1e-9;
    const std::string msg = parse_error(doc);
    EXPECT_NE(msg.find("pairs.A0-S0.weights: coil 2's block (weights[18..26])"), std::string::npos)
        << msg;
  }
  {  // a singular block keeps the directions it has: accepted
    nlohmann::json doc = valid_calibration();
    doc["pairs"]["A0-S0"]["weights"][9 + 4] = 0.0;  // coil 1: diag(1, 0, 1)
    EXPECT_EQ(parse_error(doc), "");
  }
}

TEST(CalibrationJson, PhasesAndTheDistanceLimitAreInTheirRange) {
  nlohmann::json doc = valid_calibration();
  doc["pairs"]["A0-S0"]["phase_deg"][1][2] = 1e308;
  std::string msg = parse_error(doc);
  EXPECT_EQ(msg.rfind("cal.json: pairs.A0-S0.phase_deg[1][2]: 1e+308 is outside", 0), 0u) << msg;
  EXPECT_NE(msg.find("[-720, 720] deg"), std::string::npos) << msg;
  doc = valid_calibration();
  doc["max_distance_m"] = 1e308;
  msg = parse_error(doc);
  EXPECT_EQ(msg.rfind("cal.json: max_distance_m: 1e+308 is outside", 0), 0u) << msg;
}

TEST(CalibrationJson, NumbersJsonCannotHoldAreNamedWithTheirLine) {
  const std::string text =
      "{\n \"format\": \"metrack-calibration/1\",\n \"max_distance_m\": 1e400\n}";
  const std::string msg = test::error_message([&] { parse_calibration(text, "cal.json"); });
  EXPECT_NE(msg.find("cal.json: not valid JSON (number overflow parsing '1e400' at line 3)"),
            std::string::npos)
      << msg;
}

TEST(CalibrationJson, FingerprintIgnoresPlacementsButNotHardware) {
  const Rig rig = sim::default_rig();
  Rig moved = rig;
  moved.sensors[0].placement = "right thigh";
  moved.actuators[1].drive_rms_v *= 1.1;
  EXPECT_EQ(rig_fingerprint(rig), rig_fingerprint(moved));
  Rig recharacterized = rig;
  recharacterized.sensors[2].elements[1].center_frequency_hz += 0.5;
  EXPECT_NE(rig_fingerprint(rig), rig_fingerprint(recharacterized));
  Rig rewired = rig;
  std::swap(rewired.sensors[0].elements[0].input_channel,
            rewired.sensors[0].elements[1].input_channel);
  EXPECT_NE(rig_fingerprint(rig), rig_fingerprint(rewired));
  // A rig read back from its own JSON is the same rig.
  Rig phased = rig;
  for (auto& s : phased.sensors)
    for (auto& e : s.elements) e.carrier_phase_rad = std::vector<double>(6, -1.2345678901234);
  EXPECT_EQ(rig_fingerprint(phased), rig_fingerprint(parse_rig(rig_text(phased), "r")));
  EXPECT_EQ(rig_fingerprint(rig).rfind("fnv1a64:", 0), 0u);
  // The carrier phases are what a characterization learnt about the same
  // hardware, not another rig: ticking "characterized sensors" keeps the rig.
  EXPECT_EQ(rig_fingerprint(phased), rig_fingerprint(rig));
  EXPECT_TRUE(rig_fingerprint_matches(rig_fingerprint(rig), phased));
  EXPECT_FALSE(rig_fingerprint_matches(rig_fingerprint(rewired), rig));
  EXPECT_FALSE(rig_fingerprint_matches("fnv1a64:0000000000000000", rig));
}

// A calibration set written by metrack 0.2 (the fuzz corpus's valid set) holds
// the first fingerprint version beside its rig: it still names that rig.
TEST(CalibrationJson, FingerprintsOfEarlierVersionsStillMatchTheirRig) {
  const CalibrationSet set =
      read_calibration_set(METRACK_SOURCE_DIR "/tests/fuzz/corpus/calibration_set/valid.h5");
  ASSERT_EQ(set.software_version, "0.2.0");
  const Rig rig = parse_rig(set.rig_json, "the set's rig");
  EXPECT_NE(set.rig_fingerprint, rig_fingerprint(rig));  // the earlier version
  EXPECT_TRUE(rig_fingerprint_matches(set.rig_fingerprint, rig));
  Rig other = rig;
  other.sensors[0].elements[0].gain_db += 1.0;
  EXPECT_FALSE(rig_fingerprint_matches(set.rig_fingerprint, other));
}

TEST(CalibrationJson, AMismatchNamesWhatDiffers) {
  test::TempDir dir;
  const Rig rig = sim::default_rig();
  Rig other = rig;
  other.sensors[1].elements[2].sensitivity_v_per_t *= 1.05;
  other.rig_id = "lab 2";
  CalibrationFile f;
  f.rig_fingerprint = rig_fingerprint(other);
  f.rig_hardware = rig_hardware_fields(other);
  f.pairs["A0-S0"] = PairCalibrationRecord{};
  // Written and read back: the fields survive the file.
  std::ofstream(dir.file("cal.json")) << calibration_text(f);
  const CalibrationFile back = read_calibration_file(dir.file("cal.json"));
  ASSERT_EQ(back.rig_hardware.size(), f.rig_hardware.size());
  const std::string m = rig_mismatch(back, "cal.json", rig, "rig.json");
  EXPECT_NE(m.find("rig_id: \"lab 2\" in the calibration, \"" + rig.rig_id + "\" here"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("element " + rig.sensors[1].name + ".z sensitivity_v_per_t"), std::string::npos)
      << m;
  EXPECT_EQ(m.find("input_channel"), std::string::npos) << m;  // only what differs
  // The same rig with its carrier phases: no mismatch at all.
  Rig phased = other;
  for (auto& s : phased.sensors)
    for (auto& e : s.elements) e.carrier_phase_rad = std::vector<double>(6, 0.5);
  EXPECT_EQ(rig_mismatch(back, "cal.json", phased, "rig.json"), "");
}

TEST(CalibrationJson, ResolveWarnsAboutAnotherRigsCalibration) {
  test::TempDir dir;
  const Rig rig = sim::default_rig();
  Rig other = rig;
  other.sensors[0].elements[0].sensitivity_v_per_t *= 1.05;
  CalibrationFile f;
  f.rig_fingerprint = rig_fingerprint(other);
  f.pairs["A0-S0"] = PairCalibrationRecord{};
  std::ofstream(dir.file("cal.json")) << calibration_text(f);
  const ResolvedCalibration r = resolve_calibration(dir.file("cal.json"), "", "", rig, "rig.json");
  EXPECT_NE(r.rig_mismatch.find("was trained on another rig"), std::string::npos) << r.rig_mismatch;
  EXPECT_NE(r.rig_mismatch.find(dir.file("cal.json")), std::string::npos);
  ASSERT_TRUE(r.pairs[0].has_value());
  f.rig_fingerprint = rig_fingerprint(rig);
  std::ofstream(dir.file("same.json")) << calibration_text(f);
  EXPECT_TRUE(
      resolve_calibration(dir.file("same.json"), "", "", rig, "rig.json").rig_mismatch.empty());
  // No fingerprint (metrack 0.1): applied, with a warning that it cannot be checked.
  f.rig_fingerprint.clear();
  std::ofstream(dir.file("old.json")) << calibration_text(f);
  const ResolvedCalibration old =
      resolve_calibration(dir.file("old.json"), "", "", rig, "rig.json");
  EXPECT_TRUE(old.rig_mismatch.empty());
  bool said = false;
  for (const auto& w : old.warnings) said |= w.find("no rig fingerprint") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(CalibrationJson, ResolveWithoutAFileAppliesNothingButAGivenEmptyFileIsAnError) {
  const Rig rig = sim::default_rig();
  const ResolvedCalibration none = resolve_calibration("", "", "", rig, "rig.json");
  EXPECT_FALSE(none.applied());
  ASSERT_EQ(none.pairs.size(), 8u);
  for (const auto& p : none.pairs) EXPECT_FALSE(p.has_value());
  test::TempDir dir;
  std::ofstream(dir.file("empty.json")).flush();
  EXPECT_NE(test::error_message([&] {
              resolve_calibration(dir.file("empty.json"), "", "", rig, "r");
            }).find("empty.json: empty file"),
            std::string::npos);
  EXPECT_NE(test::error_message([&] {
              resolve_calibration(dir.path().string(), "", "", rig, "r");
            }).find("is a folder"),
            std::string::npos);
}

}  // namespace
}  // namespace metrack::io
