// Command-line option values outside their plausible range
// (core/plausible_range.h, app/cli_checks.h): one clear refusal naming the
// option, the value and the range, exit 2 (CLI11's), nothing written; never a
// std::terminate, a hang or a file of NaN.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::test::CommandResult;
using metrack::test::run;
using metrack::test::TempDir;

bool has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// A refusal: non-zero exit, no crash text, the option and the words given.
void expect_refused(const CommandResult& r, const std::string& option, const std::string& words) {
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_GT(r.exit_code, 0) << "killed by a signal: " << r.output;
  EXPECT_TRUE(has(r.output, option)) << option << ": " << r.output;
  EXPECT_TRUE(has(r.output, words)) << words << ": " << r.output;
  EXPECT_FALSE(has(r.output, "terminate called")) << r.output;
}

TEST(OptionsCli, ThreadsOutsideOneTo256AreRefusedNotAborted) {
  TempDir dir;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run("calibrate --threads 100000 --train a.wav:b.tsv --rig r.json --out " +
                     dir.file("c.json"));
  expect_refused(r, "--threads", "256");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  expect_refused(run("calibrate --threads 0 --train a.wav:b.tsv --out " + dir.file("c.json")),
                 "--threads", "256");
  expect_refused(run("study table1 --threads 100000"), "--threads", "256");
  expect_refused(run("process --jobs 100000 --audio a.wav --rig r.json --out x.tsv"), "--jobs",
                 "256");
}

TEST(OptionsCli, SimulateDurationMustBeAPlausibleLength) {
  TempDir dir;
  for (const char* v : {"inf", "0", "nan", "-1", "1e308"}) {
    const auto r = run(std::string("simulate --duration ") + v + " --out " + dir.file("o"));
    expect_refused(r, "--duration", "plausible range of duration_s, (0, 604800] s");
    EXPECT_FALSE(std::filesystem::exists(dir.file("o/raw.wav"))) << v;
  }
}

TEST(OptionsCli, CharacterizationElementOptionsAreRefusedByTheirRows) {
  TempDir dir;
  const std::string base =
      "simulate --scenario characterization --duration 1 --out " + dir.file("o") + " ";
  const struct {
    const char* args;
    const char* option;
    const char* words;
  } cases[] = {
      {"--fc 1e308", "--fc", "plausible range of center_frequency_hz, [10, 192000] Hz"},
      {"--fc nan", "--fc", "center_frequency_hz"},
      {"--fc 0", "--fc", "center_frequency_hz"},
      {"--fc -1", "--fc", "center_frequency_hz"},
      {"--fc 30000", "--fc", "Nyquist"},
      {"--fb 1e308", "--fb", "plausible range of bandwidth_hz, [0.01, 20000] Hz"},
      {"--gain -1e308", "--gain", "plausible range of gain_db, [-120, 0] dB"},
      {"--sensitivity inf", "--sensitivity", "sensitivity_v_per_t"},
      {"--fc abc", "--fc", "not a number"},
  };
  for (const auto& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    expect_refused(run(base + c.args), c.option, c.words);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5)) << c.args;
    EXPECT_FALSE(std::filesystem::exists(dir.file("o/characterization.wav"))) << c.args;
  }
}

TEST(OptionsCli, MaxDistanceMustBeAPlausibleDistance) {
  TempDir dir;
  expect_refused(
      run("calibrate --max-distance inf --train a.wav:b.tsv --out " + dir.file("c.json")),
      "--max-distance", "plausible range of distance_m, (0, 10] m");
  expect_refused(run("evaluate --max-distance 1e308 --rig r.json --distances d.tsv "
                     "--reference ref.tsv"),
                 "--max-distance", "distance_m");
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.json")));
}

TEST(OptionsCli, SeedsAreIntegersFromZeroTo2To63Minus1) {
  TempDir dir;
  for (const std::string opt : {"--seed", "--rig-seed"})
    for (const char* v : {"-1", "18446744073709551616", "18446744073709551615",
                          "9223372036854775808", "1e20", "1.5", "x"}) {
      const auto r = run("simulate " + opt + " " + v + " --duration 1 --out " + dir.file("o"));
      expect_refused(r, opt, "0 to 9223372036854775807");
      EXPECT_FALSE(std::filesystem::exists(dir.file("o/raw.wav"))) << opt << " " << v;
    }
  expect_refused(run("record --device sim --seed -1 --out " + dir.file("s.h5")), "--seed",
                 "2^63-1");
  expect_refused(run("study table1 --seed 1e20"), "--seed", "2^63-1");
  const auto help = run("simulate --help");
  EXPECT_TRUE(has(help.output, "an integer 0 to 2^63-1")) << help.output;
  // The largest seed is accepted.
  const auto ok =
      run("simulate --scenario characterization --duration 0.1 --seed "
          "9223372036854775807 --out " +
          dir.file("big"));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

TEST(OptionsCli, BidsExportRefusesTheSameSessionTwice) {
  TempDir dir;
  // Refused before any session is read: a stand-in file is enough.
  std::filesystem::create_directory(dir.file("d"));
  std::ofstream(dir.file("d/s.h5")) << "x";
  std::filesystem::create_symlink(dir.file("d/s.h5"), dir.file("link.h5"));
  for (const std::string& second : {dir.file("d/s.h5"), dir.file("link.h5"), dir.file("d")}) {
    const auto r = run("export --bids " + dir.file("bids") + " --session " + dir.file("d/s.h5") +
                       " --session " + second);
    expect_refused(r, "given twice", "s.h5");
    EXPECT_FALSE(std::filesystem::exists(dir.file("bids")));
  }
}

TEST(OptionsCli, CalibrateTrainColonSuggestsOnlyItsOwnForms) {
  TempDir dir;
  std::ofstream(dir.file("rig.json")) << "{}";
  const auto r = run("calibrate --rig " + dir.file("rig.json") + " --train : --out " +
                     dir.file("c.json"));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "recording \":\": its AUDIO part is empty")) << r.output;
  // Every option the message suggests is one calibrate has.
  const auto help = run("calibrate --help");
  std::size_t at = 0;
  while ((at = r.output.find("--", at)) != std::string::npos) {
    std::size_t end = at + 2;
    while (end < r.output.size() &&
           (std::isalnum(static_cast<unsigned char>(r.output[end])) || r.output[end] == '-'))
      ++end;
    const std::string option = r.output.substr(at, end - at);
    if (option.size() > 2)
      EXPECT_TRUE(has(help.output, option + " ")) << option << ": " << r.output;
    at = end;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.json")));
}

// The simulated rig's rig.json with one top-level key changed.
std::string edited_sim_rig(const TempDir& dir, const std::string& name, const char* key,
                           const nlohmann::json& value) {
  if (!std::filesystem::exists(dir.file("sim/rig.json"))) {
    const auto r = run("simulate --scenario static --duration 0.1 --out " + dir.file("sim"));
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
  std::ifstream in(dir.file("sim/rig.json"));
  nlohmann::json rig = nlohmann::json::parse(in);
  rig[key] = value;
  std::ofstream(dir.file(name)) << rig.dump(1);
  return dir.file(name);
}

// A one-sample frame recorded nothing for 90 s and created no file: the
// plausible range of frame_size starts at 16, which records at speed.
TEST(RigCli, RecordRefusesAFrameOfOneSampleAndRecordsWithSixteen) {
  TempDir dir;
  const std::string one = edited_sim_rig(dir, "one.json", "frame_size", 1);
  const auto t0 = std::chrono::steady_clock::now();
  auto r =
      run("record --device sim --fast --duration 2 --rig " + one + " --out " + dir.file("one.h5"));
  expect_refused(r, one + ": frame_size: 1 is outside the plausible range of frame_size",
                 "[16, 8192] samples");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_FALSE(std::filesystem::exists(dir.file("one.h5")));

  const std::string sixteen = edited_sim_rig(dir, "sixteen.json", "frame_size", 16);
  const auto t1 = std::chrono::steady_clock::now();
  r = run("record --device sim --fast --duration 2 --rig " + sixteen + " --out " +
          dir.file("sixteen.h5"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(std::chrono::steady_clock::now() - t1, std::chrono::seconds(30));
  // 2 s of 16-sample frames at 48 kHz.
  EXPECT_TRUE(has(r.output, ": 6000 frames (")) << r.output;
}

// The guide's step-2 check (docs/user/real-rig.md): the template's 1.2 V rms
// drive into an interface of 1 V full scale would clip, and the audio
// interface refuses it; the simulated check must refuse it first, naming the
// actuator, its coils and outputs, the drive and the full scale. The template
// itself passes.
TEST(RigCli, TheSimulatedCheckRefusesADriveAboveTheOutputsFullScale) {
  TempDir dir;
  const std::string rig = edited_sim_rig(dir, "one-volt.json", "output_full_scale_v", 1.0);
  auto r =
      run("record --device sim --fast --duration 1 --rig " + rig + " --out " + dir.file("s.h5"));
  expect_refused(r,
                 rig +
                     ": actuators[0].drive_rms_v = 1.2 V rms (A0: coils A0.x, A0.y, A0.z on "
                     "outputs 0, 1, 2) is a 1.697 V peak, above output_full_scale_v = 1 V",
                 "lower drive_rms_v to at most 0.7071 V rms");
  EXPECT_FALSE(std::filesystem::exists(dir.file("s.h5")));
  r = run("record --device sim --fast --duration 1 --rig " + dir.file("sim/rig.json") + " --out " +
          dir.file("t.h5"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

// A channel the simulator does not have is named by the rig file's key, not
// only counted ("the simulated rig has 18").
TEST(RigCli, AChannelBeyondTheSimulatedRigNamesTheRigFilesKey) {
  TempDir dir;
  edited_sim_rig(dir, "unused.json", "rig_id", "x");  // writes sim/rig.json
  std::ifstream in(dir.file("sim/rig.json"));
  nlohmann::json rig = nlohmann::json::parse(in);
  rig["sensors"][3]["elements"][2]["input_channel"] = 20;
  std::ofstream(dir.file("wide.json")) << rig.dump(1);
  const auto r = run("record --device sim --fast --duration 1 --rig " + dir.file("wide.json") +
                     " --out " + dir.file("s.h5"));
  expect_refused(r, dir.file("wide.json") + ": sensors[3].elements[2].input_channel = 20",
                 "the simulated rig (--device sim) has input channels 0-17");
}

TEST(RecordOptionsCli, CoilsOnNeedsAHelmholtzSweep) {
  TempDir dir;
  const auto r =
      run("record --device sim --fast --duration 1 --coils-on --out " + dir.file("s.h5"));
  expect_refused(r, "--coils-on needs --helmholtz-output",
                 "without a sweep the coils always drive");
  EXPECT_FALSE(std::filesystem::exists(dir.file("s.h5")));
}

TEST(RigCli, ASimRecordingWithARigOfAnotherRateNamesTheRigFile) {
  TempDir dir;
  const std::string rig = edited_sim_rig(dir, "cd.json", "sample_rate_hz", 44100);
  const auto r =
      run("record --device sim --fast --duration 1 --rig " + rig + " --out " + dir.file("s.h5"));
  expect_refused(r, rig + ": sample_rate_hz 44100 Hz",
                 "the simulated rig (--device sim) runs at 48000 Hz");
}

// A distance of 1e308 m made evaluate print MAE "inf".
TEST(RigCli, EvaluateRefusesADistanceNoRigMeasures) {
  TempDir dir;
  edited_sim_rig(dir, "unused.json", "lab", "x");
  std::ofstream(dir.file("d.tsv")) << "time_s\tA0-S0\n0.05\t0.3\n0.1\t1e308\n";
  const auto r = run("evaluate --rig " + dir.file("sim/rig.json") + " --distances " +
                     dir.file("d.tsv") + " --reference " + dir.file("sim/reference.tsv"));
  expect_refused(r, dir.file("d.tsv") + ": line 3, column A0-S0: 1e+308", "(0, 10] m");
  EXPECT_FALSE(has(r.output, "inf")) << r.output;
}

}  // namespace
