// The command line end to end, through files, as a user runs it (issue 2).
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::test::CommandResult;
using metrack::test::run;

double mean_mae_cm(const std::string& evaluation) {
  std::smatch m;
  if (!std::regex_search(evaluation, m, std::regex("mean MAE ([0-9.]+) cm"))) return NAN;
  return std::stod(m[1]);
}

// simulate -> process -> evaluate; returns the mean MAE in cm.
double pipeline_mae_cm(const metrack::test::TempDir& dir, const std::string& simulate_args) {
  const std::string d = dir.path().string();
  const CommandResult s = run("simulate " + simulate_args + " --out " + d);
  EXPECT_EQ(s.exit_code, 0) << s.output;
  const CommandResult p =
      run("process --rig " + d + "/rig.json --audio " + d + "/raw.wav --out " + d + "/dist.tsv");
  EXPECT_EQ(p.exit_code, 0) << p.output;
  const CommandResult e = run("evaluate --rig " + d + "/rig.json --distances " + d +
                              "/dist.tsv --reference " + d + "/reference.tsv");
  EXPECT_EQ(e.exit_code, 0) << e.output;
  std::printf("%s", e.output.c_str());
  return mean_mae_cm(e.output);
}

// Figures of issue 2 (the README table holds the 60 s runs). Shorter
// recordings here; the bounds are the issue's.
constexpr double kIdealMaxCm = 0.1;      // 40 ms window on moving limbs only
constexpr double kNoiseOnlyMaxCm = 0.6;  // carriers far from resonance are noisy
constexpr double kDefaultMinCm = 0.5, kDefaultMaxCm = 2.0;

TEST(Cli, IdealNoiselessGaitIsWithinAMillimetre) {
  metrack::test::TempDir dir;
  EXPECT_LE(pipeline_mae_cm(
                dir, "--scenario gait --speed 1.0 --duration 20 --seed 1 --imperfections none"),
            kIdealMaxCm);
}

TEST(Cli, IdealNoiselessSlowGaitIsWithinAMillimetre) {
  metrack::test::TempDir dir;
  EXPECT_LE(pipeline_mae_cm(
                dir, "--scenario gait --speed 0.5 --duration 20 --seed 2 --imperfections none"),
            kIdealMaxCm);
}

TEST(Cli, ResonatorPhaseDoesNotChangeTheIdealFigureWithoutRigPhases) {
  metrack::test::TempDir dir;
  EXPECT_LE(pipeline_mae_cm(dir,
                            "--scenario gait --duration 20 --seed 1 --imperfections none "
                            "--resonator-phase"),
            kIdealMaxCm);
}

TEST(Cli, ResonatorPhaseDoesNotChangeTheIdealFigureWithRigPhases) {
  metrack::test::TempDir dir;
  EXPECT_LE(pipeline_mae_cm(dir,
                            "--scenario gait --duration 20 --seed 1 --imperfections none "
                            "--resonator-phase --rig-phases"),
            kIdealMaxCm);
}

TEST(Cli, NoiseOnlyGaitIsWithinSixMillimetres) {
  metrack::test::TempDir dir;
  EXPECT_LE(
      pipeline_mae_cm(dir, "--scenario gait --duration 20 --seed 1 --imperfections noise-only"),
      kNoiseOnlyMaxCm);
}

TEST(Cli, DefaultImperfectionsUncalibratedAreCentimetreLevel) {
  metrack::test::TempDir dir;
  const double mae = pipeline_mae_cm(dir, "--scenario gait --duration 20 --seed 1");
  EXPECT_GE(mae, kDefaultMinCm);
  EXPECT_LE(mae, kDefaultMaxCm);
}

TEST(Cli, DefaultImperfectionsWithRigPhasesGiveTheSameFigure) {
  metrack::test::TempDir a, b;
  const double without = pipeline_mae_cm(a, "--scenario gait --duration 20 --seed 1");
  const double with = pipeline_mae_cm(b, "--scenario gait --duration 20 --seed 1 --rig-phases");
  EXPECT_GE(with, kDefaultMinCm);
  EXPECT_LE(with, kDefaultMaxCm);
  // The phase only decides signs; the distance is sign-free.
  EXPECT_NEAR(with, without, 0.005);
}

// ---- bad input: one clear message, non-zero exit -------------------------

class CliBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    d_ = dir_.path().string();
    ASSERT_EQ(run("simulate --scenario static --duration 1 --out " + d_).exit_code, 0);
  }
  metrack::test::TempDir dir_;
  std::string d_;
};

TEST_F(CliBadInput, RigMissingAKey) {
  std::ifstream in(d_ + "/rig.json");
  std::string rig((std::istreambuf_iterator<char>(in)), {});
  // Keys are written in alphabetical order: shunt_ohm is the last one.
  rig = std::regex_replace(rig, std::regex(",\\s*\"shunt_ohm\": [0-9.e+-]+"), "");
  std::ofstream(d_ + "/bad.json") << rig;
  const CommandResult r =
      run("process --rig " + d_ + "/bad.json --audio " + d_ + "/raw.wav --out " + d_ + "/o.tsv");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bad.json: shunt_ohm: missing"), std::string::npos) << r.output;
}

TEST_F(CliBadInput, RigUsingAChannelTwice) {
  std::ifstream in(d_ + "/rig.json");
  std::string rig((std::istreambuf_iterator<char>(in)), {});
  rig = std::regex_replace(rig, std::regex("\"input_channel\": 5,"), "\"input_channel\": 4,");
  std::ofstream(d_ + "/bad.json") << rig;
  const CommandResult r =
      run("process --rig " + d_ + "/bad.json --audio " + d_ + "/raw.wav --out " + d_ + "/o.tsv");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("channel 4 already used"), std::string::npos) << r.output;
}

TEST_F(CliBadInput, AudioAt44kHzOrWithTooFewChannels) {
  // sox-free: write the files with the CLI's own tools is not possible, so the
  // io tests cover the format details; here: a WAV of the wrong shape.
  const std::string wav = d_ + "/short.wav";
  {
    // 2-channel 44.1 kHz PCM WAV header + a few samples.
    std::ofstream f(wav, std::ios::binary);
    auto u32 = [&](uint32_t v) { f.write(reinterpret_cast<const char*>(&v), 4); };
    auto u16 = [&](uint16_t v) { f.write(reinterpret_cast<const char*>(&v), 2); };
    const uint32_t frames = 100, bytes = frames * 4;
    f.write("RIFF", 4);
    u32(36 + bytes);
    f.write("WAVE", 4);
    f.write("fmt ", 4);
    u32(16);
    u16(1);
    u16(2);
    u32(44100);
    u32(44100 * 4);
    u16(4);
    u16(16);
    f.write("data", 4);
    u32(bytes);
    for (uint32_t i = 0; i < frames * 2; ++i) u16(0);
  }
  const CommandResult r =
      run("process --rig " + d_ + "/rig.json --audio " + wav + " --out " + d_ + "/o.tsv");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("sample rate 44100 Hz, the rig expects 48000 Hz"), std::string::npos)
      << r.output;
}

TEST_F(CliBadInput, TruncatedWav) {
  std::filesystem::resize_file(d_ + "/raw.wav", std::filesystem::file_size(d_ + "/raw.wav") / 2);
  const CommandResult r =
      run("process --rig " + d_ + "/rig.json --audio " + d_ + "/raw.wav --out " + d_ + "/o.tsv");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("truncated"), std::string::npos) << r.output;
}

TEST_F(CliBadInput, ReferenceLackingANode) {
  ASSERT_EQ(
      run("process --rig " + d_ + "/rig.json --audio " + d_ + "/raw.wav --out " + d_ + "/d.tsv")
          .exit_code,
      0);
  std::ifstream in(d_ + "/reference.tsv");
  std::ofstream out(d_ + "/ref2.tsv");
  std::string line;
  while (std::getline(in, line)) {
    // Drop the three S2 position columns (10, 11, 12: after time and A0 A1 S0 S1).
    std::vector<std::string> f;
    std::size_t start = 0;
    while (true) {
      const auto tab = line.find('\t', start);
      f.push_back(line.substr(start, tab - start));
      if (tab == std::string::npos) break;
      start = tab + 1;
    }
    for (std::size_t i = 0; i < f.size(); ++i)
      if (i < 13 || i > 15) out << (i ? "\t" : "") << f[i];
    out << "\n";
  }
  out.close();
  const CommandResult r = run("evaluate --rig " + d_ + "/rig.json --distances " + d_ +
                              "/d.tsv --reference " + d_ + "/ref2.tsv");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no columns S2_x S2_y S2_z for node S2"), std::string::npos) << r.output;
}

TEST_F(CliBadInput, NanSamplesBecomeNaAndDoNotCrash) {
  // Overwrite some samples of the float WAV's data with NaN bytes.
  const std::string wav = d_ + "/raw.wav";
  {
    std::fstream f(wav, std::ios::in | std::ios::out | std::ios::binary);
    const float nan = std::nanf("");
    f.seekp(-static_cast<std::streamoff>(18 * 4 * 20000), std::ios::end);  // ~0.4 s before the end
    for (int i = 0; i < 18 * 64; ++i) f.write(reinterpret_cast<const char*>(&nan), 4);
  }
  const CommandResult r =
      run("process --rig " + d_ + "/rig.json --audio " + wav + " --out " + d_ + "/o.tsv");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("NaN or Inf samples"), std::string::npos) << r.output;
  std::ifstream in(d_ + "/o.tsv");
  std::string all((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(all.find("n/a"), std::string::npos);
}

TEST(CliUsage, EveryCommandHasHelp) {
  for (const char* c : {"process", "evaluate"}) {
    const CommandResult r = run(std::string(c) + " --help");
    EXPECT_EQ(r.exit_code, 0) << c;
    EXPECT_NE(r.output.find("--rig"), std::string::npos) << c;
  }
  EXPECT_NE(run("simulate --help").output.find("--scenario"), std::string::npos);
  EXPECT_NE(run("frobnicate").exit_code, 0);
  EXPECT_NE(
      run("simulate --scenario jog --duration 1 --out /tmp/x").output.find("scenario \"jog\""),
      std::string::npos);
}

// Several recordings in one call: --out must name each one's output (a
// pattern), and then each gets its own table.
TEST(CliUsage, ProcessOfSeveralRecordingsWritesOneTableEach) {
  metrack::test::TempDir dir;
  for (const char* rec : {"a", "b"}) {
    const CommandResult r = run(std::string("simulate --duration 2 --seed ") +
                                (rec[0] == 'a' ? "1" : "2") + " --out " + dir.file(rec));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const std::string inputs = " --rig " + dir.file("a/rig.json") + " --audio " +
                             dir.file("a/raw.wav") + " --audio " + dir.file("b/raw.wav");
  CommandResult r = run("process" + inputs + " --out " + dir.file("d.tsv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("give a pattern"), std::string::npos) << r.output;
  r = run("process" + inputs + " --jobs 2 --out '" + dir.file("{parent}.tsv") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* rec : {"a", "b"}) {
    std::ifstream in(dir.file(std::string(rec) + ".tsv"));
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header.rfind("time_s\tA0-S0", 0), 0u) << rec;
  }
}

}  // namespace
