// Spatial calibration through the command line (issue 4): calibrate, apply
// with process --calibration, the simulated Table 1, and bad input.
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/rig.h"
#include "io/calibration_json.h"
#include "io/rig_json.h"
#include "io/session_h5/calibration_set.h"
#include "tests/support/cli_runner.h"
#include "tests/support/files.h"
#include "tests/support/reference_shift.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::test::shift_reference;

using metrack::test::run;

double mean_mae_cm(const std::string& text) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("mean MAE ([0-9.]+) cm"))) return NAN;
  return std::stod(m[1]);
}

// Three 30 s gait recordings of one rig: two subjects to train, one to validate.
class CalibrateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new metrack::test::TempDir;
    for (int s = 1; s <= 3; ++s) {
      const auto r = run("simulate --scenario gait --duration 30 --seed " + std::to_string(s) +
                         " --out " + rec(s));
      ASSERT_EQ(r.exit_code, 0) << r.output;
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string rec(int s) { return dir_->path().string() + "/g" + std::to_string(s); }
  static std::string spec(int s) { return rec(s) + "/raw.wav:" + rec(s) + "/reference.tsv"; }
  static std::string path(const std::string& f) { return dir_->path().string() + "/" + f; }
  static metrack::test::TempDir* dir_;
};
metrack::test::TempDir* CalibrateCli::dir_ = nullptr;

// Issue 11: a reference whose clock is off. The validation recording's
// reference with every time stamp 137 ms early (its clock behind the audio):
// --align auto finds +0.137 s within 2 ms, and the calibration validates as
// with the true time base; --align none on it validates worse.
TEST_F(CalibrateCli, AlignAutoFindsTheOffsetOfAShiftedReference) {
  const std::string shifted = path("shifted-reference.tsv");
  shift_reference(rec(3) + "/reference.tsv", shifted, -0.137);
  const std::string base = "calibrate --rig " + rec(1) + "/rig.json --method lm --train " +
                           spec(1) + " --train " + spec(2) + " --force --out " + path("a.json");
  const auto validation_after = [](const std::string& out) {
    std::smatch m;
    const std::string v = out.substr(out.find("validation recordings:"));
    return std::regex_search(v, m, std::regex("mean MAE [0-9.]+ cm -> ([0-9.]+) cm"))
               ? std::stod(m[1])
               : NAN;
  };
  const auto true_time = run(base + " --validate " + spec(3));
  ASSERT_EQ(true_time.exit_code, 0) << true_time.output;
  const auto found = run(base + " --validate " + rec(3) + "/raw.wav:" + shifted + " --align auto");
  ASSERT_EQ(found.exit_code, 0) << found.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      found.output, m, std::regex("reference offset ([-+0-9.]+) s \\(auto[^\n]*g3/raw.wav")))
      << found.output;
  EXPECT_NEAR(std::stod(m[1]), 0.137, 0.002) << found.output;
  EXPECT_NEAR(validation_after(found.output), validation_after(true_time.output), 0.05)
      << found.output;
  const auto ignored = run(base + " --validate " + rec(3) + "/raw.wav:" + shifted);
  ASSERT_EQ(ignored.exit_code, 0) << ignored.output;
  EXPECT_GT(validation_after(ignored.output), validation_after(found.output) + 0.2)
      << ignored.output;
  // A given offset is applied as given; nonsense is refused by name.
  const auto given = run(base + " --validate " + rec(3) + "/raw.wav:" + shifted + " --align 0.137");
  ASSERT_EQ(given.exit_code, 0) << given.output;
  EXPECT_NE(given.output.find("reference offset +0.1370 s (given)"), std::string::npos)
      << given.output;
  const auto bad = run(base + " --validate " + spec(3) + " --align soon");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--align soon"), std::string::npos) << bad.output;
}

// Issue 11: sessions recorded with `metrack record` (their own rig, raw
// samples and the simulator's truth as stored reference) train and validate
// like audio + reference pairs; the calibration they give validates better
// than none; a session without raw samples or without a reference is refused.
TEST_F(CalibrateCli, TrainsOnRecordedSessionsWithTheirStoredReference) {
  for (int s = 1; s <= 3; ++s) {
    const auto r = run("record --device sim --fast --duration 20 --scenario gait --seed " +
                       std::to_string(s) + " --out " + path("s" + std::to_string(s) + ".h5"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const auto r = run("calibrate --rig " + rec(1) + "/rig.json --method lm --train " +
                     path("s1.h5") + " --train " + path("s2.h5") + " --validate " + path("s3.h5") +
                     " --align auto --force --out " + path("sessions.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("reference offset"), std::string::npos)  // stored: nothing to align
      << r.output;
  std::smatch m;
  const std::string validation = r.output.substr(r.output.find("validation recordings:"));
  ASSERT_TRUE(std::regex_search(validation, m, std::regex("mean MAE ([0-9.]+) cm -> ([0-9.]+) cm")))
      << r.output;
  EXPECT_LT(std::stod(m[2]), 0.6 * std::stod(m[1])) << r.output;
  EXPECT_EQ(metrack::io::read_calibration_file(path("sessions.json")).pairs.size(), 8u);

  ASSERT_EQ(
      run("record --device sim --fast --duration 2 --no-raw --out " + path("noraw.h5")).exit_code,
      0);
  const auto no_raw = run("calibrate --rig " + rec(1) + "/rig.json --train " + path("noraw.h5") +
                          " --force --out " + path("x.json"));
  EXPECT_NE(no_raw.exit_code, 0);
  EXPECT_NE(no_raw.output.find("noraw.h5"), std::string::npos) << no_raw.output;
}

// Issue 11: a session recorded on hardware stores no reference; the optical
// system's TSV comes beside it (SESSION.h5:REFERENCE), on its own clock.
TEST_F(CalibrateCli, ASessionWithItsOpticalReferenceFileIsAlignedAndTrainedOn) {
  // A session of the audio alone (as the audio interface would record it).
  ASSERT_EQ(run("record --device replay:" + rec(2) + "/raw.wav --rig " + rec(2) +
                "/rig.json --out " + path("hw.h5"))
                .exit_code,
            0);
  shift_reference(rec(2) + "/reference.tsv", path("hw-reference.tsv"), 0.640);
  const auto r = run("calibrate --rig " + rec(1) + "/rig.json --method lm --train " + spec(1) +
                     " --train " + path("hw.h5") + ":" + path("hw-reference.tsv") +
                     " --align auto --force --out " + path("hw.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m,
                                std::regex("reference offset ([-+0-9.]+) s \\(auto[^\n]*hw.h5")))
      << r.output;
  EXPECT_NEAR(std::stod(m[1]), -0.640, 0.002) << r.output;
  // Without its reference the session cannot train.
  const auto alone = run("calibrate --rig " + rec(1) + "/rig.json --train " + path("hw.h5") +
                         " --force --out " + path("hw2.json"));
  EXPECT_NE(alone.exit_code, 0);
  EXPECT_NE(alone.output.find("stores no reference"), std::string::npos) << alone.output;
}

// Issue 11: --set-out stores what a calibration was trained on (each
// recording's id and per-frame field ratios and reference distances, the
// phases, the tables); h5py reads it with the documented layout; --set
// retrains it without the audio and gives the weights that training from the
// recordings gives, for both methods.
TEST_F(CalibrateCli, CalibrationSetStoresTheTrainingAndRetrainsItExactly) {
  ASSERT_EQ(run("record --device sim --fast --duration 10 --scenario gait --seed 4 --subject P04 "
                "--task walk --out " +
                path("set-s4.h5"))
                .exit_code,
            0);
  const std::string rig = rec(1) + "/rig.json";
  const std::string inputs =
      " --train " + spec(1) + " --train " + path("set-s4.h5") + " --validate " + spec(3);
  const auto weights_of = [](const std::string& file) {
    std::map<std::string, std::array<double, 27>> out;
    for (const auto& [name, p] : metrack::io::read_calibration_file(file).pairs)
      std::copy(p.calibration.weights.begin(), p.calibration.weights.end(), out[name].begin());
    return out;
  };
  const auto expect_same = [&](const std::string& a, const std::string& b) {
    const auto wa = weights_of(a), wb = weights_of(b);
    ASSERT_EQ(wa.size(), 8u);
    ASSERT_EQ(wb.size(), wa.size());
    for (const auto& [name, w] : wa)
      for (int k = 0; k < 27; ++k)
        EXPECT_NEAR(wb.at(name)[k], w[k], 1e-12 * std::max(1.0, std::abs(w[k]))) << name << k;
  };
  for (const std::string method : {"lm", "paper-gd"}) {
    const std::string cal = path("set-" + method + ".json"), set = path("set-" + method + ".h5");
    const auto r = run("calibrate --rig " + rig + " --method " + method + inputs + " --out " + cal +
                       " --set-out " + set + " --operator JD --force");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto again = run("calibrate --set " + set + " --method " + method + " --out " +
                           path("again-" + method + ".json") + " --force");
    ASSERT_EQ(again.exit_code, 0) << again.output;
    expect_same(cal, path("again-" + method + ".json"));
    // The same validation table, from the set's own validation data.
    const auto table = [](const std::string& out) {
      const auto from = out.find("validation recordings:");
      return out.substr(from, out.find("wrote ", from) - from);
    };
    EXPECT_EQ(table(again.output), table(r.output));
  }
  // Another method on the stored data.
  const auto lm = run("calibrate --set " + path("set-paper-gd.h5") + " --method lm --out " +
                      path("gd-then-lm.json") + " --force");
  ASSERT_EQ(lm.exit_code, 0) << lm.output;
  expect_same(path("set-lm.json"), path("gd-then-lm.json"));

  // h5py: the documented layout, the calibration JSON byte for byte, and the
  // SHA-256 of every file it names.
  ASSERT_FALSE(std::string(METRACK_H5PY_PYTHON).empty()) << "python3-h5py";
  const auto check =
      metrack::test::run_program(std::string(METRACK_H5PY_PYTHON) + " " + METRACK_SOURCE_DIR +
                                 "/tests/support/check_calibration_set.py " + path("set-lm.h5") +
                                 " " + path("set-lm.json") + " " + rec(1) + "/raw.wav " + rec(1) +
                                 "/reference.tsv " + path("set-s4.h5") + " " + rec(3) + "/raw.wav");
  EXPECT_EQ(check.exit_code, 0) << check.output;
  // 3 recordings x 8 pairs; 30 + 10 + 30 s at 93.75 frames/s, less the first
  // 40 ms window of each.
  EXPECT_NE(check.output.find("ok 3 24 "), std::string::npos) << check.output;
  const auto set = metrack::io::read_calibration_set(path("set-lm.h5"));
  ASSERT_EQ(set.recordings.size(), 3u);
  EXPECT_EQ(set.operator_name, "JD");
  EXPECT_EQ(set.recordings[1].subject, "P04");
  EXPECT_EQ(set.recordings[1].task, "walk");
  EXPECT_EQ(set.recordings[1].alignment, "stored");
  EXPECT_EQ(set.recordings[2].role, "validation");
  EXPECT_NEAR(set.recordings[0].duration_s, 30.0, 1e-9);

  // Files stay sacred: an existing set is refused without --force, named,
  // and left as it was; --set with recordings is refused; a damaged set is
  // refused by name.
  const std::string before = metrack::test::file_bytes(path("set-lm.h5"));
  const auto refused = run("calibrate --rig " + rig + " --method lm" + inputs + " --out " +
                           path("new.json") + " --set-out " + path("set-lm.h5"));
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.output.find("set-lm.h5"), std::string::npos) << refused.output;
  EXPECT_EQ(metrack::test::file_bytes(path("set-lm.h5")), before);
  const auto both = run("calibrate --set " + path("set-lm.h5") + " --train " + spec(1) + " --out " +
                        path("x.json"));
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.output.find("either --set or --train"), std::string::npos) << both.output;
  {
    std::ofstream cut(path("cut.h5"), std::ios::binary);
    cut << before.substr(0, before.size() / 2);
  }
  const auto damaged = run("calibrate --set " + path("cut.h5") + " --out " + path("x.json"));
  EXPECT_NE(damaged.exit_code, 0);
  EXPECT_NE(damaged.output.find("cut.h5"), std::string::npos) << damaged.output;
  EXPECT_FALSE(std::filesystem::exists(path("x.json")));
}

TEST_F(CalibrateCli, TrainedWeightsLowerTheValidationErrorAndProcessAppliesThem) {
  for (const std::string method : {"lm", "paper-gd"}) {
    const std::string cal = path("cal-" + method + ".json");
    const auto r =
        run("calibrate --rig " + rec(1) + "/rig.json --train " + spec(1) + " --train " + spec(2) +
            " --validate " + spec(3) + " --method " + method + " --out " + cal);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // It names the rig it was trained on (issue 9).
    EXPECT_EQ(metrack::io::read_calibration_file(cal).rig_fingerprint,
              metrack::rig_fingerprint(metrack::io::read_rig_file(rec(1) + "/rig.json")));
    // The validation table's line: before -> after.
    std::smatch m;
    const std::string validation = r.output.substr(r.output.find("validation recordings:"));
    ASSERT_TRUE(
        std::regex_search(validation, m, std::regex("mean MAE ([0-9.]+) cm -> ([0-9.]+) cm")))
        << r.output;
    const double before = std::stod(m[1]), after = std::stod(m[2]);
    EXPECT_LT(after, 0.6 * before) << method;
    // process --calibration then evaluate gives the calibrate's figure.
    const auto p = run("process --rig " + rec(3) + "/rig.json --audio " + rec(3) +
                       "/raw.wav --calibration " + cal + " --out " + path("d.tsv") + " --force");
    ASSERT_EQ(p.exit_code, 0) << p.output;
    const auto e = run("evaluate --rig " + rec(3) + "/rig.json --distances " + path("d.tsv") +
                       " --reference " + rec(3) + "/reference.tsv");
    EXPECT_NEAR(mean_mae_cm(e.output), after, 0.002) << e.output;
    // The file holds every pair, 27 weights, phases, MAE before/after.
    const auto file = metrack::io::read_calibration_file(cal);
    EXPECT_EQ(file.method, method);
    EXPECT_EQ(file.pairs.size(), 8u);
    for (const auto& [name, pc] : file.pairs) {
      EXPECT_LT(pc.train_mae_after_m, pc.train_mae_before_m) << name;
      EXPECT_GE(pc.train_samples, 27u);
    }
  }
}

TEST_F(CalibrateCli, CalibrationFileRoundTrip) {
  metrack::io::CalibrationFile f;
  f.method = "lm";
  f.training = {"a.wav", "b.wav"};
  metrack::io::PairCalibrationRecord r;
  for (int k = 0; k < 27; ++k) r.calibration.weights[k] = 0.1 * k - 1.3e-7 * k * k;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.calibration.phase_rad(i, j) = -1.6 + 0.01 * (3 * i + j);
  r.train_mae_before_m = 0.011;
  r.train_mae_after_m = 0.004;
  f.pairs["A0-S0"] = r;
  metrack::io::write_calibration_file(path("rt.json"), f);
  const auto g = metrack::io::read_calibration_file(path("rt.json"));
  ASSERT_EQ(g.pairs.count("A0-S0"), 1u);
  const auto& q = g.pairs.at("A0-S0");
  for (int k = 0; k < 27; ++k) EXPECT_EQ(q.calibration.weights[k], r.calibration.weights[k]);
  EXPECT_NEAR((q.calibration.phase_rad - r.calibration.phase_rad).norm(), 0.0, 1e-14);
  EXPECT_EQ(g.training, f.training);
  EXPECT_DOUBLE_EQ(q.train_mae_after_m, 0.004);
}

TEST_F(CalibrateCli, ReferenceThatDoesNotOverlapTheRecording) {
  std::ifstream in(rec(2) + "/reference.tsv");
  std::ofstream out(path("late.tsv"));
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  while (std::getline(in, line)) {
    const auto tab = line.find('\t');
    char t[32];
    std::snprintf(t, sizeof t, "%.6f", std::stod(line.substr(0, tab)) + 1000.0);
    out << t << line.substr(tab) << "\n";
  }
  out.close();
  const auto r = run("calibrate --rig " + rec(1) + "/rig.json --train " + rec(2) +
                     "/raw.wav:" + path("late.tsv") + " --out " + path("x.json"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("does not overlap"), std::string::npos) << r.output;
}

TEST_F(CalibrateCli, FewerValidSamplesThanWeights) {
  const auto r = run("calibrate --rig " + rec(1) + "/rig.json --train " + spec(1) +
                     " --max-distance 0.05 --out " + path("x.json"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("at least 27"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("A0-S0: 0 training samples within 0.05 m"), std::string::npos)
      << r.output;
}

TEST_F(CalibrateCli, CalibrationWhosePairsDoNotMatchTheRig) {
  ASSERT_EQ(run("calibrate --rig " + rec(1) + "/rig.json --train " + spec(1) +
                " --method lm --out " + path("c.json"))
                .exit_code,
            0);
  nlohmann::json doc = nlohmann::json::parse(std::ifstream(path("c.json")));
  doc["pairs"]["A7-S9"] = doc["pairs"]["A0-S0"];
  std::ofstream(path("c2.json")) << doc.dump();
  const auto r = run("process --rig " + rec(1) + "/rig.json --audio " + rec(1) +
                     "/raw.wav --calibration " + path("c2.json") + " --out " + path("o.tsv"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("pair A7-S9 is not a pair of"), std::string::npos) << r.output;
}

TEST_F(CalibrateCli, NanInTheReference) {
  std::ifstream in(rec(2) + "/reference.tsv");
  std::ofstream out(path("nan.tsv"));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    if (++n == 50)
      line = std::regex_replace(line, std::regex("\t[-0-9.]+"), "\tNaN",
                                std::regex_constants::format_first_only);
    out << line << "\n";
  }
  out.close();
  const auto r = run("calibrate --rig " + rec(1) + "/rig.json --train " + rec(2) +
                     "/raw.wav:" + path("nan.tsv") + " --out " + path("x.json"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("line 50"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("NaN"), std::string::npos) << r.output;
}

// Whether process `pid` has a handler for SIGINT installed.
bool catches_sigint(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("SigCgt:", 0) == 0)
      return (std::stoull(line.substr(7), nullptr, 16) >> (SIGINT - 1)) & 1;
  return false;
}

TEST_F(CalibrateCli, CtrlCStopsCleanlyAndKeepsTheBestWeights) {
  // Ctrl-C while the recordings are read: reading finishes, then every descent
  // stops at its first iteration and the file is still written.
  const std::string cal = path("int.json");
  const std::string cmd = std::string(METRACK_CLI) + " calibrate --rig " + rec(1) +
                          "/rig.json --train " + spec(1) + " --train " + spec(2) + " --train " +
                          spec(3) + " --method paper-gd --threads 1 --out " + cal + " > " +
                          path("int.log") + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), nullptr);
    _exit(127);
  }
  // SIGINT only once the child catches it (its SigCgt mask in /proc): on a
  // loaded machine 150 ms after fork() may still be before main().
  for (int k = 0; k < 500 && !catches_sigint(pid); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream log(path("int.log"));
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  ASSERT_TRUE(WIFEXITED(status)) << text;
  EXPECT_EQ(WEXITSTATUS(status), 130) << text;
  EXPECT_NE(text.find("interrupted"), std::string::npos) << text;
  const auto file = metrack::io::read_calibration_file(cal);
  EXPECT_EQ(file.pairs.size(), 8u);
  for (const auto& [name, pc] : file.pairs) {
    EXPECT_EQ(pc.stop_reason, "cancelled") << name;
    for (double w : pc.calibration.weights) EXPECT_TRUE(std::isfinite(w)) << name;
  }
}

TEST(StudyCli, Table1OnTheSimulatedRig) {
  // A fifth of the paper's durations and LM keep this under half a minute.
  const auto r = run("study table1 --seed 1 --duration-scale 0.2 --method lm");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::printf("%s", r.output.c_str());
  auto row = [&](const std::string& label) {
    std::smatch m;
    const std::regex re(label +
                        " +([0-9.]+)(?: \\[[0-9.]+\\])? +([0-9.]+)(?: \\[[0-9.]+\\])? +"
                        "([0-9.]+)(?: \\[[0-9.]+\\])? +([0-9.]+)");
    EXPECT_TRUE(std::regex_search(r.output, m, re)) << label;
    return std::array<double, 4>{std::stod(m[1]), std::stod(m[2]), std::stod(m[3]),
                                 std::stod(m[4])};
  };
  const auto none = row("without training"), b = row("Scenario B"), ab = row("Scenarios A and B"),
             floor = row("noise only \\(ideal hardware\\)");
  // Issue 4: training on B (or A and B) brings the B mean MAE below the
  // untrained figure and within 25 % of the noise-only figure.
  EXPECT_LT(b[2], none[2]);
  EXPECT_LT(ab[2], none[2]);
  EXPECT_LE(b[2], 1.25 * floor[2]);
  EXPECT_LE(ab[2], 1.25 * floor[2]);
}

}  // namespace
