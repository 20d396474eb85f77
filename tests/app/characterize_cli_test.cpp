// Sensor characterization through the command line (issue 3), as a lab
// engineer runs it: simulate a sweep, characterize, write into the rig.
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/units.h"
#include "io/audio_file.h"
#include "io/rig_json.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::test::run;
using nlohmann::json;

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

TEST(CharacterizeCli, SweepToRigUpdate) {
  metrack::test::TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_EQ(run("simulate --scenario static --duration 1 --out " + d + "/rig").exit_code, 0);
  const auto sim = run("simulate --scenario characterization --element S1-Y --duration 30 --seed 4 --out " + d);
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const json truth = read_json(d + "/truth.json");
  const auto r = run("characterize --audio " + d + "/characterization.wav --sensor-channel 0 "
                     "--reference-channel 1 --reference-sensitivity " +
                     std::to_string(truth["reference_sensitivity_v_per_t"].get<double>()) +
                     " --out " + d + "/params.json --rig " + d + "/rig/rig.json --element S1-Y --update");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("sweep"), std::string::npos);
  const json params = read_json(d + "/params.json");
  EXPECT_EQ(params["format"], "metrack-characterization/1");
  // Against the simulator's truth (issue 3's bounds).
  EXPECT_NEAR(params["center_frequency_hz"].get<double>(), truth["peak_frequency_hz"].get<double>(), 0.3);
  EXPECT_NEAR(params["sensitivity_v_per_t"].get<double>() / truth["peak_sensitivity_v_per_t"].get<double>(),
              1.0, 0.03);
  EXPECT_LE(params["fit"]["sweep_error_db"].get<double>(), params["fit"]["bandpass_error_db"].get<double>());
  for (const auto& db : params["carrier_residual_db"]) EXPECT_LT(std::abs(db.get<double>()), 1.0);
  // The rig now carries the element's fitted parameters and carrier phases,
  // and other keys and elements are as before.
  const metrack::Rig rig = metrack::io::read_rig_file(d + "/rig/rig.json");
  const auto& e = rig.sensors[1].elements[1];
  EXPECT_NEAR(e.center_frequency_hz, params["center_frequency_hz"].get<double>(), 1e-3);
  EXPECT_NEAR(e.sensitivity_v_per_t, params["sensitivity_v_per_t"].get<double>(), 1.0);
  ASSERT_TRUE(e.carrier_phase_rad.has_value());
  ASSERT_EQ(e.carrier_phase_rad->size(), 6u);
  EXPECT_NEAR(metrack::rad_to_deg((*e.carrier_phase_rad)[0]),
              params["carrier_phase_deg"][0].get<double>(), 1e-6);
  EXPECT_FALSE(rig.sensors[1].elements[0].carrier_phase_rad.has_value());
  EXPECT_DOUBLE_EQ(rig.sensors[0].elements[0].center_frequency_hz, 7485.8);
}

// ---- bad input ----------------------------------------------------------

class CharacterizeBadInput : public ::testing::Test {
 protected:
  // A 2-channel sweep file with the given channels (ME, reference).
  std::string write_sweep(const std::string& name, double seconds, float reference_scale,
                          bool clip_reference) {
    const std::string src = dir_.path().string() + "/src";
    if (!std::filesystem::exists(src + "/characterization.wav")) {
      EXPECT_EQ(run("simulate --scenario characterization --duration 30 --out " + src).exit_code, 0);
    }
    metrack::io::AudioReader in(src + "/characterization.wav");
    const auto frames = static_cast<metrack::SampleIndex>(seconds * 48000);
    std::vector<float> v(static_cast<std::size_t>(frames) * 2);
    in.read(v.data(), frames);
    for (metrack::SampleIndex n = 0; n < frames; ++n) {
      v[2 * n + 1] *= reference_scale;
      if (clip_reference && n % 1000 == 0) v[2 * n + 1] = 1.0f;
    }
    const std::string path = dir_.path().string() + "/" + name;
    metrack::io::AudioWriter out(path, 2, 48000);
    out.write(v.data(), frames);
    out.close();
    return path;
  }
  std::string characterize(const std::string& wav, const std::string& extra = "--reference-sensitivity 20000") {
    const auto r = run("characterize --audio " + wav + " --sensor-channel 0 --reference-channel 1 " + extra);
    EXPECT_NE(r.exit_code, 0) << r.output;
    return r.output;
  }
  metrack::test::TempDir dir_;
};

TEST_F(CharacterizeBadInput, SilentReference) {
  const auto out = characterize(write_sweep("silent.wav", 30, 0.0f, false));
  EXPECT_NE(out.find("reference"), std::string::npos) << out;
  EXPECT_NE(out.find("silent"), std::string::npos) << out;
}

TEST_F(CharacterizeBadInput, ClippedReference) {
  const auto out = characterize(write_sweep("clipped.wav", 30, 1.0f, true));
  EXPECT_NE(out.find("reference"), std::string::npos) << out;
  EXPECT_NE(out.find("clip"), std::string::npos) << out;
}

TEST_F(CharacterizeBadInput, SweepTooShortForTheResolution) {
  const auto out = characterize(write_sweep("short.wav", 5, 1.0f, false));
  EXPECT_NE(out.find("too short"), std::string::npos) << out;
}

TEST_F(CharacterizeBadInput, NoResonanceInsideTheBand) {
  const std::string d = dir_.path().string() + "/off";
  ASSERT_EQ(run("simulate --scenario characterization --fc 8400 --duration 30 --out " + d).exit_code, 0);
  const auto out = characterize(d + "/characterization.wav");
  EXPECT_NE(out.find("no resonance"), std::string::npos) << out;
}

TEST_F(CharacterizeBadInput, NonPositiveReferenceSensitivity) {
  const auto out = characterize(write_sweep("ok.wav", 30, 1.0f, false), "--reference-sensitivity -5");
  EXPECT_NE(out.find("--reference-sensitivity"), std::string::npos) << out;
  EXPECT_NE(out.find("positive"), std::string::npos) << out;
}

TEST_F(CharacterizeBadInput, UnknownElement) {
  const auto r = run("simulate --scenario characterization --element S9-Q --out " + dir_.path().string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("S9-Q"), std::string::npos) << r.output;
}

}  // namespace
