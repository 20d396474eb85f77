// Issue 9, end to end as a user runs metrack: no command destroys or silently
// changes a file, and bad input gets one clear message that names it. Each
// case here was seen on metrack 0.1 (destroyed data, exit 0, or a bare library
// message).
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/rig.h"
#include "io/audio_file.h"
#include "io/calibration_json.h"
#include "io/rig_json.h"
#include "tests/support/cli_runner.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using metrack::test::CommandResult;
using metrack::test::run;

bool has(const CommandResult& r, const std::string& text) {
  return r.output.find(text) != std::string::npos;
}

// Files in a folder that the run left behind (temporaries, partial outputs).
std::vector<std::string> listing(const std::string& folder) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(folder)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// One 3 s simulated recording (rig.json, raw.wav, reference.tsv) per test.
class FileSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    d_ = dir_.path().string();
    const CommandResult s = run("simulate --scenario gait --duration 3 --out " + d_);
    ASSERT_EQ(s.exit_code, 0) << s.output;
  }
  std::string f(const std::string& name) const { return d_ + "/" + name; }
  std::string process(const std::string& out, const std::string& extra = "") const {
    return "process --rig " + f("rig.json") + " --audio " + f("raw.wav") + " --out " + out + " " +
           extra;
  }
  metrack::test::TempDir dir_;
  std::string d_;
};

// ------------------------------------------------ outputs never replace inputs ---

TEST_F(FileSafety, ProcessNeverWritesOntoItsOwnRecordingUnderAnyName) {
  const std::string before = metrack::test::file_bytes(f("raw.wav"));
  fs::create_symlink(f("raw.wav"), f("link.tsv"));
  fs::create_directory(f("sub"));
  for (const std::string& out :
       {f("raw.wav"), f("link.tsv"), d_ + "/./sub/../raw.wav", f("rig.json")}) {
    for (const char* force : {"", "--force"}) {
      const CommandResult r = run(process(out, force));
      EXPECT_EQ(r.exit_code, 1) << out << " " << force;
      EXPECT_TRUE(has(r, "an output never replaces an input")) << r.output;
    }
  }
  EXPECT_EQ(metrack::test::file_bytes(f("raw.wav")), before);  // 0.1 truncated it to 55 bytes
}

TEST_F(FileSafety, CalibrateNeverReplacesTheRigItTrainsOn) {
  const std::string rig = metrack::test::file_bytes(f("rig.json"));
  for (const std::string& out : {f("rig.json"), f("reference.tsv"), f("raw.wav")}) {
    const CommandResult r = run("calibrate --rig " + f("rig.json") + " --train " + f("raw.wav") +
                                ":" + f("reference.tsv") + " --method lm --force --out " + out);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_TRUE(has(r, "an output never replaces an input")) << r.output;
  }
  EXPECT_EQ(metrack::test::file_bytes(f("rig.json")), rig);
}

TEST_F(FileSafety, AnExistingOutputIsRefusedUnlessForced) {
  const std::string reference = metrack::test::file_bytes(f("reference.tsv"));
  // process --out reference.tsv overwrote the optical reference in 0.1.
  CommandResult r = run(process(f("reference.tsv")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "reference.tsv: exists; choose another name (--force replaces it)"))
      << r.output;
  EXPECT_EQ(metrack::test::file_bytes(f("reference.tsv")), reference);
  // simulate into a folder that holds a recording.
  r = run("simulate --scenario static --duration 1 --out " + d_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "exists")) << r.output;
  EXPECT_EQ(metrack::test::file_bytes(f("reference.tsv")), reference);
  // characterize --out, calibrate --out, export-audio --out: the same rule.
  std::ofstream(f("taken.json")) << "mine\n";
  r = run("simulate --scenario characterization --element S0-X --duration 8 --out " + f("c"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("characterize --audio " + f("c/characterization.wav") +
          " --sensor-channel 0 --reference-channel 1 --reference-sensitivity 20000 --out " +
          f("taken.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "taken.json: exists")) << r.output;
  r = run("calibrate --rig " + f("rig.json") + " --train " + f("raw.wav") + ":" +
          f("reference.tsv") + " --method lm --out " + f("taken.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(metrack::test::file_bytes(f("taken.json")), "mine\n");
  // --force replaces.
  r = run(process(f("reference.tsv"), "--force"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(metrack::test::file_bytes(f("reference.tsv")).rfind("time_s\tA0-S0", 0), 0u);
}

TEST_F(FileSafety, AFailedRunLeavesTheOldFileAndNoPartialOne) {
  std::ofstream(f("d.tsv")) << "earlier results\n";
  // A recording cut in half: processing fails after some frames were written.
  fs::copy_file(f("raw.wav"), f("cut.wav"));
  fs::resize_file(f("cut.wav"), fs::file_size(f("cut.wav")) / 2);
  const auto before = listing(d_);
  const CommandResult r = run("process --rig " + f("rig.json") + " --audio " + f("cut.wav") +
                              " --out " + f("d.tsv") + " --force");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "truncated")) << r.output;
  EXPECT_EQ(metrack::test::file_bytes(f("d.tsv")), "earlier results\n");
  EXPECT_EQ(listing(d_), before);  // no temporary or partial file
}

// --------------------------------------------------- characterize --update ---

class CharacterizeUpdate : public FileSafety {
 protected:
  void SetUp() override {
    FileSafety::SetUp();
    const CommandResult s =
        run("simulate --scenario characterization --element S1-Y --duration 16 --out " + f("c"));
    ASSERT_EQ(s.exit_code, 0) << s.output;
  }
  std::string characterize(const std::string& audio, const std::string& extra) const {
    return "characterize --audio " + audio +
           " --sensor-channel 0 --reference-channel 1 --reference-sensitivity 20000 --rig " +
           f("rig.json") + " " + extra;
  }
  std::vector<std::string> backups() const {
    std::vector<std::string> out;
    for (const auto& name : listing(d_))
      if (name.rfind("rig.json.bak-", 0) == 0) out.push_back(name);
    return out;
  }
};

// 0.1 wrote S1-Y's sweep into S3-Z (47 Hz away) without a word.
TEST_F(CharacterizeUpdate, ASweepOfAnotherElementIsNotWrittenUnlessForced) {
  const std::string rig = metrack::test::file_bytes(f("rig.json"));
  CommandResult r = run(characterize(f("c/characterization.wav"), "--element S3-Z --update"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "Hz from S3-Z's 7712.9 Hz in the rig")) << r.output;
  EXPECT_TRUE(has(r, "fails the quality gates")) << r.output;
  EXPECT_TRUE(has(r, "element S3-Z")) << r.output;  // the fit is still shown
  EXPECT_EQ(metrack::test::file_bytes(f("rig.json")), rig);
  EXPECT_TRUE(backups().empty());
  // Forced: written, and the old rig is kept beside it.
  r = run(characterize(f("c/characterization.wav"), "--element S3-Z --update --force"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(backups().size(), 1u);
  EXPECT_EQ(metrack::test::file_bytes(f(backups()[0])), rig);
  const metrack::Rig updated = metrack::io::read_rig_file(f("rig.json"));  // valid
  EXPECT_NEAR(updated.sensors[3].elements[2].center_frequency_hz, 7666.0, 0.5);
}

// 0.1 wrote a fit of coherence 0.11 and 7.8 dB error into the rig, exit 0.
TEST_F(CharacterizeUpdate, AFitThatDoesNotFollowTheFieldIsNotWritten) {
  // The ME channel of one sweep with the reference of another (another seed):
  // both look right on their own, but they are unrelated.
  ASSERT_EQ(
      run("simulate --scenario characterization --element S1-Y --duration 16 --seed 7 --out " +
          f("c7"))
          .exit_code,
      0);
  {
    // Build the mixed file with the CLI's own library through the test's eyes:
    // channels of two float WAVs, same length and header.
    const std::string a = metrack::test::file_bytes(f("c/characterization.wav")),
                      b = metrack::test::file_bytes(f("c7/characterization.wav"));
    ASSERT_EQ(a.size(), b.size());
    std::string mixed = a;
    const std::size_t data = a.find("data") + 8;
    for (std::size_t i = data + 4; i + 4 <= mixed.size(); i += 8) mixed.replace(i, 4, b, i, 4);
    std::ofstream(f("mixed.wav"), std::ios::binary) << mixed;
  }
  const std::string rig = metrack::test::file_bytes(f("rig.json"));
  const CommandResult r =
      run(characterize(f("mixed.wav"), "--element S1-Y --update --out " + f("p.json")));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(has(r, "quality: coherence")) << r.output;
  EXPECT_EQ(metrack::test::file_bytes(f("rig.json")), rig);
  const auto json = nlohmann::json::parse(
      metrack::test::file_bytes(f("p.json")));  // the fit is kept for inspection
  EXPECT_FALSE(json["quality"]["passed"].get<bool>());
  EXPECT_LT(json["fit"]["mean_coherence"].get<double>(), 0.5);
}

TEST_F(CharacterizeUpdate, AGoodFitIsWrittenAndTheOldRigKept) {
  const std::string rig = metrack::test::file_bytes(f("rig.json"));
  CommandResult r = run(characterize(f("c/characterization.wav"), "--element S1-Y --update"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r, "the previous rig is kept as")) << r.output;
  ASSERT_EQ(backups().size(), 1u);
  EXPECT_EQ(metrack::test::file_bytes(f(backups()[0])), rig);
  EXPECT_NE(metrack::test::file_bytes(f("rig.json")), rig);
  // --rig-out: a new file, the rig itself untouched.
  const std::string updated = metrack::test::file_bytes(f("rig.json"));
  r = run(characterize(f("c/characterization.wav"),
                       "--element S1-Y --update --rig-out " + f("rig2.json")));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(metrack::test::file_bytes(f("rig.json")), updated);
  EXPECT_NO_THROW(metrack::io::read_rig_file(f("rig2.json")));
  r = run(characterize(f("c/characterization.wav"),
                       "--element S1-Y --update --rig-out " + f("c/characterization.wav")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "an output never replaces an input")) << r.output;
}

// --------------------------------------------------------------- calibrations ---

TEST_F(FileSafety, AnEmptyOrBrokenCalibrationIsAnErrorEverywhere) {
  std::ofstream(f("empty.json")).flush();
  std::ofstream(f("types.json")) << R"({"format": "metrack-calibration/1", "pairs": {"A0-S0":
    {"weights": [1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1,1,0,0,0,1,0,0,0,1],
     "phase_deg": [[0,0,0],[0,0,0],[0,0,0]], "train_mae_m": {"before": "x"}}}})";
  for (const std::string& cal : {f("empty.json"), f("types.json"), d_}) {
    CommandResult r = run(process(f("d.tsv"), "--calibration " + cal));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_TRUE(has(r, "metrack: error: " + cal + ": ")) << r.output;
    EXPECT_FALSE(has(r, "json.exception")) << r.output;
    EXPECT_FALSE(fs::exists(f("d.tsv")));
    r = run("record --device sim --fast --duration 1 --calibration " + cal + " --out " + f("s.h5"));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_FALSE(fs::exists(f("s.h5")));  // 0.1 recorded it, uncalibrated
  }
  EXPECT_TRUE(has(run(process(f("d.tsv"), "--calibration " + f("types.json"))),
                  "pairs.A0-S0.train_mae_m.before: expected a number, got \"x\""));
}

TEST_F(FileSafety, ACalibrationOfAnotherRigIsAppliedWithAWarning) {
  const metrack::Rig rig = metrack::io::read_rig_file(f("rig.json"));
  ASSERT_EQ(
      run("simulate --scenario static --duration 1 --rig-seed 2 --out " + f("other")).exit_code, 0);
  const metrack::Rig other = metrack::io::read_rig_file(f("other/rig.json"));
  metrack::io::CalibrationFile cal;
  cal.pairs["A0-S0"] = {};
  cal.rig_fingerprint = metrack::rig_fingerprint(other);
  metrack::io::write_calibration_file(f("other.json"), cal);
  cal.rig_fingerprint = metrack::rig_fingerprint(rig);
  metrack::io::write_calibration_file(f("own.json"), cal);
  CommandResult r = run(process(f("a.tsv"), "--calibration " + f("other.json")));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r, "warning: " + f("other.json") + " was trained on another rig")) << r.output;
  r = run(process(f("b.tsv"), "--calibration " + f("own.json")));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(has(r, "another rig")) << r.output;
  r = run("record --device replay:" + f("raw.wav") + " --rig " + f("rig.json") + " --calibration " +
          f("other.json") + " --out " + f("s.h5"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r, "was trained on another rig")) << r.output;
}

// ----------------------------------------------------------------- sessions ---

TEST_F(FileSafety, AReRecordedSessionKeepsItsMetadataAndNamesItsSource) {
  ASSERT_EQ(run("record --device sim --fast --duration 1 --subject P07 --task \"walk 1 m/s\" "
                "--operator JD "
                "--notes \"first try\" --out " +
                f("s.h5"))
                .exit_code,
            0);
  const CommandResult r = run("record --device replay:" + f("s.h5") + " --out " + f("s2.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_FALSE(std::string(METRACK_H5PY_PYTHON).empty())
      << "python3-h5py (packaging/install-deps.sh)";
  const auto meta = [&](const std::string& file) {
    const CommandResult p = metrack::test::run_program(
        std::string(METRACK_H5PY_PYTHON) + " -c \"import h5py; m = h5py.File('" + file +
        "', 'r')['metadata'].attrs; print('|'.join(m[k] for k in "
        "['subject','task','operator','notes','start_time_utc','source']))\"");
    EXPECT_EQ(p.exit_code, 0) << p.output;
    return p.output;
  };
  const std::string first = meta(f("s.h5")), second = meta(f("s2.h5"));
  EXPECT_EQ(first.substr(0, first.rfind('|')), second.substr(0, second.rfind('|')));
  EXPECT_NE(first.find("P07|walk 1 m/s|JD|first try|"), std::string::npos) << first;
  EXPECT_NE(first.find("|sim (gait"), std::string::npos) << first;
  EXPECT_NE(second.find("|replay:" + f("s.h5")), std::string::npos) << second;
}

TEST_F(FileSafety, ASessionWhoseSamplesAreNotFloat32IsRefusedByName) {
  ASSERT_EQ(run("record --device sim --fast --duration 1 --out " + f("s.h5")).exit_code, 0);
  for (const std::string type : {"bool", "uint8", "int32"}) {
    const std::string file = f("s_" + type + ".h5");
    fs::copy_file(f("s.h5"), file);
    const CommandResult p = metrack::test::run_program(
        std::string(METRACK_H5PY_PYTHON) + " -c \"import h5py, numpy as np; f = h5py.File('" +
        file +
        "', 'r+'); d = f['raw/samples'][:]; del f['raw/samples']; "
        "f.create_dataset('raw/samples', data=(d * 1000).astype(np." +
        (type == "bool" ? "bool_" : type) +
        "), maxshape=(None, d.shape[1]), chunks=(4800, d.shape[1])); f.close()\"");
    ASSERT_EQ(p.exit_code, 0) << p.output;
    for (const std::string& cmd : {"process --session " + file + " --out " + f("d.tsv"),
                                   "record --device replay:" + file + " --out " + f("r.h5")}) {
      const CommandResult r = run(cmd);
      EXPECT_EQ(r.exit_code, 1) << cmd << "\n" << r.output;  // 0.1: exit 0, every distance n/a
      EXPECT_TRUE(has(r, file + ": /raw/samples is stored as")) << r.output;
      EXPECT_FALSE(fs::exists(f("d.tsv")) || fs::exists(f("r.h5")));
    }
  }
}

// ------------------------------------------------ input accepted but wrong ---

TEST_F(FileSafety, ARecordingShorterThanOneEstimateIsAnError) {
  // A float WAV of 100 frames, and one with an empty data chunk.
  metrack::test::write_wav(f("short.wav"), 18, 48000, 100);
  metrack::test::write_wav(f("empty.wav"), 18, 48000, 0);
  for (const auto& [file, why] :
       {std::pair{f("short.wav"), "100 samples"}, {f("empty.wav"), "holds no samples"}}) {
    CommandResult r =
        run("process --rig " + f("rig.json") + " --audio " + file + " --out " + f("d.tsv"));
    EXPECT_EQ(r.exit_code, 1) << r.output;  // 0.1: exit 0, a header-only table
    EXPECT_TRUE(has(r, file + ": " + why)) << r.output;
    EXPECT_FALSE(fs::exists(f("d.tsv")));
    r = run("record --device replay:" + file + " --rig " + f("rig.json") + " --out " + f("s.h5"));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_FALSE(fs::exists(f("s.h5")));
  }
}

TEST_F(FileSafety, EvaluateRefusesWhatCannotBeComparedAndSaysWhatIsPartial) {
  ASSERT_EQ(run(process(f("d.tsv"))).exit_code, 0);
  const std::string table = metrack::test::file_bytes(f("d.tsv")),
                    reference = metrack::test::file_bytes(f("reference.tsv"));
  const auto lines = [](const std::string& text, std::size_t n) {
    std::size_t at = 0;
    for (std::size_t k = 0; k < n && at != std::string::npos; ++k) at = text.find('\n', at + 1);
    return text.substr(0, at + 1);
  };
  const auto evaluate = [&](const std::string& distances, const std::string& ref) {
    return run("evaluate --rig " + f("rig.json") + " --distances " + distances + " --reference " +
               ref);
  };
  std::ofstream(f("header.tsv")) << lines(table, 1);
  CommandResult r = evaluate(f("header.tsv"), f("reference.tsv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "header.tsv: holds no estimates")) << r.output;
  std::ofstream(f("ref2.tsv")) << lines(reference, 3);  // two rows: 5 ms
  r = evaluate(f("d.tsv"), f("ref2.tsv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "ref2.tsv: covers")) << r.output;
  std::ofstream(f("ref1s.tsv")) << lines(reference, 202);  // 0 to 1 s of the 3 s
  r = evaluate(f("d.tsv"), f("ref1s.tsv"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::regex_search(
      r.output,
      std::regex(
          "warning: .*ref1s.tsv: covers 0.00 to 1.00 s.*only 3[0-9] % of them are compared")))
      << r.output;
  // One pair's column removed.
  std::string cut;
  for (std::size_t at = 0; at < table.size();) {
    const std::size_t end = table.find('\n', at);
    std::string line = table.substr(at, end - at);
    std::size_t t1 = line.find('\t'), t2 = line.find('\t', t1 + 1);
    cut += line.substr(0, t1) + line.substr(t2) + "\n";
    at = end + 1;
  }
  std::ofstream(f("cut.tsv")) << cut;
  r = evaluate(f("cut.tsv"), f("reference.tsv"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r, "cut.tsv: has no column for A0-S0 of the rig")) << r.output;
  // A negative distance.
  std::string negative = table;
  negative.replace(negative.find('\t', negative.find('\n') + 1) + 1, 9, "-1e308");
  std::ofstream(f("neg.tsv")) << negative;
  r = evaluate(f("neg.tsv"), f("reference.tsv"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(has(r, "neg.tsv: line 2, column A0-S0: -1e308 is negative")) << r.output;
}

TEST_F(FileSafety, OptionsTheSourceWouldIgnoreAreRefused) {
  const struct {
    std::string args, message;
  } cases[] = {
      {"--device sim --real-time --fast", "--fast excludes --real-time"},
      {"--device sim --helmholtz-output 6", "--helmholtz-output applies to an audio interface"},
      {"--device sim --reference " + f("reference.tsv"),
       "--reference applies to the replay of an audio file"},
      {"--device replay:" + f("raw.wav") + " --rig " + f("rig.json") + " --fast",
       "--fast applies to --device sim"},
      {"--device replay:" + f("raw.wav") + " --rig " + f("rig.json") + " --scenario wand",
       "--scenario applies to --device sim"},
      {"--device sim --host-api ALSA", "--host-api applies to an audio interface"},
  };
  for (const auto& c : cases) {
    const CommandResult r = run("record " + c.args + " --duration 1 --out " + f("s.h5"));
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_TRUE(has(r, c.message)) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(f("s.h5")));
  }
  // A session under an audio file's name.
  const CommandResult r = run("record --device sim --duration 1 --out " + f("x.wav"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "a session is an HDF5 file; name it .h5")) << r.output;
  EXPECT_FALSE(fs::exists(f("x.wav")));
}

TEST_F(FileSafety, MessagesNameTheFileAndTheKey) {
  ASSERT_EQ(run(process(f("d.tsv"))).exit_code, 0);
  fs::create_directory(f("folder"));
  // A folder given as a file, to every command that reads one.
  const std::string folder = f("folder");
  for (const std::string& cmd :
       {"process --rig " + folder + " --audio " + f("raw.wav") + " --out " + f("o.tsv"),
        "process --rig " + f("rig.json") + " --audio " + folder + " --out " + f("o.tsv"),
        "evaluate --rig " + f("rig.json") + " --distances " + folder + " --reference " +
            f("reference.tsv"),
        "evaluate --rig " + f("rig.json") + " --distances " + f("d.tsv") + " --reference " + folder,
        "characterize --audio " + folder +
            " --sensor-channel 0 --reference-channel 1 --reference-sensitivity 1"}) {
    const CommandResult r = run(cmd);
    EXPECT_EQ(r.exit_code, 1) << cmd;
    EXPECT_TRUE(has(r, "metrack: error: " + folder + ": ")) << cmd << "\n" << r.output;
    EXPECT_TRUE(has(r, "is a folder")) << r.output;
    EXPECT_FALSE(has(r, "basic_filebuf")) << r.output;
  }
  // 1e400 in a rig.
  std::string rig = metrack::test::file_bytes(f("rig.json"));
  rig = std::regex_replace(rig, std::regex("\"shunt_ohm\": [0-9.e+-]+"), "\"shunt_ohm\": 1e400");
  std::ofstream(f("big.json")) << rig;
  CommandResult r =
      run("process --rig " + f("big.json") + " --audio " + f("raw.wav") + " --out " + f("o.tsv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(std::regex_search(
      r.output,
      std::regex("big.json: not valid JSON \\(number overflow parsing '1e400' at line [0-9]+\\)")))
      << r.output;
  // characterize at 1 Hz.
  metrack::test::write_wav(f("onehz.wav"), 2, 1, 100, 1, '\1');
  r = run("characterize --audio " + f("onehz.wav") +
          " --sensor-channel 0 --reference-channel 1 --reference-sensitivity 20000");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "onehz.wav: sample rate 1 Hz; the 6-9 kHz sweep needs at least 18000 Hz"))
      << r.output;
  // simulate --out FILE
  r = run("simulate --duration 1 --out " + f("raw.wav"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r, "raw.wav: is a file, expected a folder")) << r.output;
}

// ----------------------------------------- the real-hardware characterization ---

TEST_F(FileSafety, ASessionsRawSamplesExportToAudioAndProcessAsTheSessionDoes) {
  // A session of the simulated rig, exported and re-processed: the same
  // distances as the session itself gives.
  ASSERT_EQ(run("record --device sim --fast --duration 2 --out " + f("s.h5")).exit_code, 0);
  CommandResult r = run("export-audio --session " + f("s.h5") + " --out " + f("s.wav"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r, "18 channels, 96256 samples")) << r.output;
  ASSERT_EQ(run("process --session " + f("s.h5") + " --out " + f("a.tsv")).exit_code, 0);
  ASSERT_EQ(
      run("process --rig " + f("rig.json") + " --audio " + f("s.wav") + " --out " + f("b.tsv"))
          .exit_code,
      0);
  EXPECT_EQ(metrack::test::file_bytes(f("a.tsv")), metrack::test::file_bytes(f("b.tsv")));
  // A subset of channels, in the order given; refusals.
  r = run("export-audio --session " + f("s.h5") + " --channels 3,0 --out " + f("two.flac"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r, "2 channels")) << r.output;
  EXPECT_TRUE(has(run("export-audio --session " + f("s.h5") + " --channels 18 --out " + f("x.wav")),
                  "--channels: 18, but"));
  EXPECT_TRUE(has(run("export-audio --session " + f("s.h5") + " --out " + f("s.wav")), "exists"));
  EXPECT_TRUE(has(run("export-audio --session " + f("s.h5") + " --out " + f("s.h5")),
                  "an output never replaces an input"));
}

// Issue 9: a flipped bit made H5Fopen hang for minutes, or HDF5 print
// "infinite loop closing library" after metrack's own message.
TEST_F(FileSafety, ADamagedSessionFailsFastWithOneMessage) {
  ASSERT_EQ(run("record --device sim --fast --duration 0.5 --out " + f("s.h5")).exit_code, 0);
  const std::string bytes = metrack::test::file_bytes(f("s.h5"));
  for (const std::size_t offset : {31u, 53u, 60u, 300u}) {
    std::string flipped = bytes;
    flipped[offset] = static_cast<char>(flipped[offset] ^ 1);
    const std::string path = f("flip" + std::to_string(offset) + ".h5");
    std::ofstream(path, std::ios::binary) << flipped;
    for (const std::string& cmd : {"process --session " + path + " --out " + f("d.tsv"),
                                   "record --device replay:" + path + " --out " + f("r.h5")}) {
      const CommandResult r = run(cmd);
      EXPECT_EQ(r.exit_code, 1) << cmd;
      EXPECT_TRUE(has(r, "metrack: error: " + path + ": truncated or damaged")) << r.output;
      EXPECT_FALSE(has(r, "infinite loop")) << r.output;
      EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    }
  }
}

// Issue 9: `record --helmholtz-output` wrote only sessions and `characterize`
// read only audio files. A sweep recorded into a session characterizes exactly
// as the same samples in an audio file.
TEST_F(FileSafety, ASweepRecordedIntoASessionCharacterizesAsItsAudioDoes) {
  ASSERT_EQ(run("simulate --scenario characterization --element S0-Z --duration 12 --out " + f("c"))
                .exit_code,
            0);
  // The sweep on channels 0 and 1 of an 18-channel recording, as on a rig's interface.
  {
    metrack::io::AudioReader in(f("c/characterization.wav"));
    metrack::io::AudioWriter out(f("sweep18.wav"), 18, 48000.0);
    std::vector<float> two(2 * 4800), wide(18 * 4800, 0.0f);
    while (const auto n = in.read(two.data(), 4800)) {
      for (metrack::SampleIndex k = 0; k < n; ++k) {
        wide[18 * k] = two[2 * k];
        wide[18 * k + 1] = two[2 * k + 1];
      }
      out.write(wide.data(), n);
    }
    out.close();
  }
  CommandResult r = run("record --device replay:" + f("sweep18.wav") + " --rig " + f("rig.json") +
                        " --out " + f("sweep.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string args =
      " --sensor-channel 0 --reference-channel 1 --reference-sensitivity 20000";
  r = run("characterize --session " + f("sweep.h5") + args + " --out " + f("from-session.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("characterize --audio " + f("sweep18.wav") + args + " --out " + f("from-audio.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("export-audio --session " + f("sweep.h5") + " --channels 0,1 --out " + f("exported.wav"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("characterize --audio " + f("exported.wav") + args + " --out " + f("from-export.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto a = nlohmann::json::parse(metrack::test::file_bytes(f("from-session.json")));
  auto b = nlohmann::json::parse(metrack::test::file_bytes(f("from-audio.json")));
  auto c = nlohmann::json::parse(metrack::test::file_bytes(f("from-export.json")));
  for (auto* j : {&a, &b, &c}) j->erase("source");  // names its input
  EXPECT_EQ(a, b);  // the same samples: the same fit, to the last digit
  EXPECT_EQ(a, c);
  EXPECT_TRUE(a["quality"].is_object());
  EXPECT_NEAR(a["center_frequency_hz"].get<double>(), 7564.0, 1.0);
}

// ------------------------------------------------------------ the full pose ---

// Splits a TSV into its header and rows (n/a as NaN).
std::pair<std::vector<std::string>, std::vector<std::vector<double>>> read_table(
    const std::string& path) {
  std::ifstream in(path);
  std::string line;
  const auto split = [](const std::string& l) {
    std::vector<std::string> out;
    for (std::size_t at = 0;;) {
      const auto tab = l.find('\t', at);
      out.push_back(l.substr(at, tab - at));
      if (tab == std::string::npos) break;
      at = tab + 1;
    }
    return out;
  };
  std::getline(in, line);
  const auto header = split(line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    for (const auto& field : split(line)) v.push_back(field == "n/a" ? NAN : std::stod(field));
    rows.push_back(v);
  }
  return {header, rows};
}

// Issue 9: "a full relative pose" had no output. Static ideal hardware with the
// rig's phases: every pair's pose equals the simulator's truth.
TEST_F(FileSafety, ProcessWritesEveryPairsPoseAsTheReferenceHasIt) {
  ASSERT_EQ(run("simulate --scenario static --duration 2 --imperfections none --rig-phases --out " +
                f("p"))
                .exit_code,
            0);
  const CommandResult r = run("process --rig " + f("p/rig.json") + " --audio " + f("p/raw.wav") +
                              " --out " + f("p/d.tsv") + " --pose-out " + f("p/pose.tsv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto [ph, pose] = read_table(f("p/pose.tsv"));
  const auto [rh, ref] = read_table(f("p/reference.tsv"));
  const auto col = [](const std::vector<std::string>& h, const std::string& name) {
    return static_cast<std::size_t>(std::find(h.begin(), h.end(), name) - h.begin());
  };
  ASSERT_GT(pose.size(), 150u);
  const auto& last = pose.back();
  const auto& truth = ref.front();  // static: every row holds the same pose
  const auto q = [&, &rh = rh](const std::string& node) {
    return Eigen::Quaterniond(truth[col(rh, node + "_qw")], truth[col(rh, node + "_qx")],
                              truth[col(rh, node + "_qy")], truth[col(rh, node + "_qz")]);
  };
  const auto p = [&, &rh = rh](const std::string& node) {
    return Eigen::Vector3d(truth[col(rh, node + "_x")], truth[col(rh, node + "_y")],
                           truth[col(rh, node + "_z")]);
  };
  for (const std::string a : {"A0", "A1"})
    for (const std::string s : {"S0", "S1", "S2", "S3"}) {
      const std::string pair = a + "-" + s;
      const Eigen::Matrix3d ra = q(a).toRotationMatrix();
      Eigen::Vector3d rel = ra.transpose() * (p(s) - p(a));
      if (rel.x() < 0) rel = -rel;  // hemisphere +x
      const Eigen::Vector3d got(last[col(ph, pair + "_x")], last[col(ph, pair + "_y")],
                                last[col(ph, pair + "_z")]);
      EXPECT_LT((got - rel).norm(), 2e-4) << pair;  // 0.2 mm: the tables' 7 decimals
      const Eigen::Quaterniond want(Eigen::Matrix3d(ra.transpose() * q(s).toRotationMatrix()));
      const Eigen::Quaterniond shown(last[col(ph, pair + "_qw")], last[col(ph, pair + "_qx")],
                                     last[col(ph, pair + "_qy")], last[col(ph, pair + "_qz")]);
      EXPECT_LT(shown.angularDistance(want), 1e-3) << pair;  // radians
    }
}

TEST_F(FileSafety, ASessionOfCharacterizedSensorsStoresTheirPose) {
  ASSERT_EQ(
      run("record --device sim --fast --duration 1 --rig-phases --out " + f("s.h5")).exit_code, 0);
  const CommandResult p = metrack::test::run_program(
      std::string(METRACK_H5PY_PYTHON) + " -c \"import h5py, numpy as np; f = h5py.File('" +
      f("s.h5") +
      "', 'r'); p = f['frames/pose_position_m'][:]; r = f['frames/pose_rotation'][:]; "
      "ok = np.isfinite(p[:, :, 0]); d = f['frames/distance_m'][:]; "
      "print(ok.sum(), np.nanmax(np.abs(np.linalg.norm(p, axis=2) - d)), "
      "np.nanmax(np.abs(np.einsum('fpij,fpkj->fpik', r, r) - np.eye(3))))\"");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  std::istringstream out(p.output);
  long posed = 0;
  double distance_gap = 1, orthogonality = 1;
  out >> posed >> distance_gap >> orthogonality;
  EXPECT_LT(distance_gap, 1e-9) << p.output;   // |position| is the distance
  EXPECT_LT(orthogonality, 1e-9) << p.output;  // a proper rotation
  // The session holds the poses the pipeline gave: re-processed, the same count.
  const CommandResult r = run("process --session " + f("s.h5") + " --out " + f("d.tsv") +
                              " --pose-out " + f("pose.tsv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto [header, rows] = read_table(f("pose.tsv"));
  long in_table = 0;
  for (const auto& row : rows)
    for (std::size_t c = 1; c < header.size(); ++c)
      in_table += header[c].size() > 2 && header[c].substr(header[c].size() - 2) == "_x" &&
                  std::isfinite(row[c]);
  EXPECT_GT(posed, 300) << p.output;  // most pairs most of the time (8 x 94 estimates)
  EXPECT_EQ(posed, in_table);
}

}  // namespace
