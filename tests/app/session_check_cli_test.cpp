// Every command that reads a session checks it as strictly as `process`
// always did (io/session_h5/session_reader.h, io/record/session_replay.h's
// session_rig): a session edited with h5py into a size the file cannot hold,
// non-finite or repeated frame times, absurd distances marked valid, pair
// names that are not the rig's, a broken /rig_json or /calibration_json, an
// absurd or inconsistent sample rate or frame size, an event without a time
// or an unknown estimator attribute is refused by every command, in one
// message that names the file and what is wrong, within 5 s, and no output
// file is left.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using metrack::test::CommandResult;
using metrack::test::run;

struct Mutation {
  std::string name;
  std::string python;  // statements on the open h5py.File `f` (numpy as np)
  std::string expect;  // what the refusal says besides the file's name
};

class SessionCheckCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new metrack::test::TempDir();
    const auto r = run("record --device sim --fast --duration 2 --subject P01 --task walk --out " + dir_->file("s.h5"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static std::string f(const std::string& name) { return dir_->file(name); }

  // A copy of the recorded session with `python` applied to it.
  static std::string mutated(const Mutation& m) {
    const std::string file = f(m.name + ".h5");
    fs::copy_file(f("s.h5"), file, fs::copy_options::overwrite_existing);
    const std::string script = f(m.name + ".py");
    std::ofstream(script) << "import sys, h5py, numpy as np\nf = h5py.File(sys.argv[1], 'r+')\n"
                          << m.python << "\nf.close()\n";
    EXPECT_FALSE(std::string(METRACK_H5PY_PYTHON).empty()) << "python3-h5py";
    const CommandResult p =
        metrack::test::run_program(std::string(METRACK_H5PY_PYTHON) + " " + script + " " + file);
    EXPECT_EQ(p.exit_code, 0) << m.name << ": " << p.output;
    return file;
  }

  // Every command that reads a session, writing into `out` (a fresh folder).
  static std::vector<std::string> commands(const std::string& session, const std::string& out) {
    return {"process --session " + session + " --out " + out + "/d.tsv",
            "record --device replay:" + session + " --out " + out + "/r.h5",
            "calibrate --train " + session + " --out " + out + "/c.json",
            "gait --session " + session,
            "export --session " + session + " --csv " + out + "/x.csv",
            "export --session " + session + " --gait-csv " + out + "/g.csv",
            "export --session " + session + " --bids " + out + "/bids",
            "export --session " + session + " --report " + out + "/r.pdf",
            "export-audio --session " + session + " --out " + out + "/a.wav"};
  }

  static metrack::test::TempDir* dir_;
};

metrack::test::TempDir* SessionCheckCli::dir_ = nullptr;

const std::vector<Mutation>& mutations() {
  static const std::vector<Mutation> m = {
      // Sizes the file cannot hold (the issue: a 17.8 GB partial WAV, 5.7 GB RSS).
      {"raw_1e12", "f['raw/samples'].resize(10**12, axis=0)", "/raw/samples declares"},
      {"frames_1e9", "[f['frames/' + k].resize(10**9, axis=0) for k in f['frames'].keys()]",
       "/frames/"},
      // Frame times.
      {"time_inf", "t = f['frames/time_s']; t[-1] = np.inf", "/frames/time_s["},
      {"time_nan", "t = f['frames/time_s']; t[3] = np.nan", "/frames/time_s[3]"},
      {"time_repeated", "t = f['frames/time_s']; t[5] = t[4]", "/frames/time_s[5]"},
      // Distances marked valid that are no measurement.
      {"distance_negative",
       "d = f['frames/distance_m']; r = f['frames/reason']; x = d[10]; x[0] = -0.2751; d[10] = x; "
       "y = r[10]; y[0] = 0; r[10] = y",
       "/frames/distance_m[frame 10, pair A0-S0]"},
      {"distance_nan_valid",
       "d = f['frames/distance_m']; r = f['frames/reason']; x = d[12]; x[1] = np.nan; d[12] = x; "
       "y = r[12]; y[1] = 0; r[12] = y",
       "/frames/distance_m[frame 12, pair A0-S1]"},
      {"distance_inf",
       "d = f['frames/distance_m']; r = f['frames/reason']; x = d[7]; x[0] = np.inf; d[7] = x; "
       "y = r[7]; y[0] = 0; r[7] = y",
       "/frames/distance_m[frame 7"},
      {"distance_1e308",
       "d = f['frames/distance_m']; r = f['frames/reason']; x = d[7]; x[0] = 1e308; d[7] = x; "
       "y = r[7]; y[0] = 0; r[7] = y",
       "distance_m"},
      // Pair names against the rig.
      {"pairs_swapped",
       "n = [s.decode() if isinstance(s, bytes) else s for s in f.attrs['pair_names']]; "
       "n[0], n[1] = n[1], n[0]; f.attrs['pair_names'] = n",
       "pair_names"},
      {"pairs_duplicated",
       "n = [s.decode() if isinstance(s, bytes) else s for s in f.attrs['pair_names']]; "
       "n[1] = n[0]; f.attrs['pair_names'] = n",
       "pair_names"},
      {"pairs_renamed",
       "n = [s.decode() if isinstance(s, bytes) else s for s in f.attrs['pair_names']]; "
       "n[0] = 'A9-S9'; f.attrs['pair_names'] = n",
       "pair_names"},
      {"pairs_non_ascii",
       "n = [s.decode() if isinstance(s, bytes) else s for s in f.attrs['pair_names']]; "
       "n[0] = 'A0-S\\u00e9'; f.attrs['pair_names'] = n",
       "pair_names[0]"},
      // The JSON datasets.
      {"rig_json_invalid", "del f['rig_json']; f['rig_json'] = '{\"format\": '", "/rig_json"},
      {"calibration_json_broken", "f['calibration_json'] = '{\"format\": \"metrack-calibration/1\"'",
       "/calibration_json"},
      {"calibration_json_empty_object", "f['calibration_json'] = '{}'", "/calibration_json"},
      // Sample rate and frame size.
      {"rate_0", "f.attrs['sample_rate_hz'] = np.float64(0)", "sample_rate_hz"},
      {"rate_negative", "f.attrs['sample_rate_hz'] = np.float64(-48000)", "sample_rate_hz"},
      {"rate_nan", "f.attrs['sample_rate_hz'] = np.float64('nan')", "sample_rate_hz"},
      {"rate_1e300", "f.attrs['sample_rate_hz'] = np.float64(1e300)", "sample_rate_hz"},
      {"rate_44100", "f.attrs['sample_rate_hz'] = np.float64(44100)", "sample_rate_hz"},
      {"frame_size_0", "f.attrs['frame_size'] = np.int64(0)", "frame_size"},
      {"frame_size_513", "f.attrs['frame_size'] = np.int64(513)", "frame_size"},
      // An event without a time (dropped silently before).
      {"event_nan",
       "f['events/time_s'].resize(1, axis=0); f['events/label'].resize(1, axis=0); "
       "f['events/time_s'][0] = np.nan; f['events/label'][0] = b'step'",
       "/events/time_s[0]"},
      // The session's own estimator attribute, not the --estimator option.
      {"estimator_bogus", "f.attrs['estimator'] = 'bogus'", "root attribute estimator"},
  };
  return m;
}

TEST_F(SessionCheckCli, TheRecordedSessionPassesEveryCheck) {
  const std::string out = f("ok");
  fs::create_directories(out);
  for (const std::string& cmd :
       {"process --session " + f("s.h5") + " --out " + out + "/d.tsv",
        "record --device replay:" + f("s.h5") + " --out " + out + "/r.h5",
        "export --session " + f("s.h5") + " --csv " + out + "/x.csv",
        "export --session " + f("s.h5") + " --bids " + out + "/bids",
        "export-audio --session " + f("s.h5") + " --out " + out + "/a.wav"}) {
    const CommandResult r = run(cmd);
    EXPECT_EQ(r.exit_code, 0) << cmd << "\n" << r.output;
  }
}

TEST_F(SessionCheckCli, EveryCommandRefusesAnEditedSessionByName) {
  for (const Mutation& m : mutations()) {
    const std::string session = mutated(m);
    const std::string out = f("out_" + m.name);
    fs::create_directories(out);
    for (const std::string& cmd : commands(session, out)) {
      const auto start = std::chrono::steady_clock::now();
      const CommandResult r = run(cmd);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (r.output.find("built without Qt") != std::string::npos) continue;
      EXPECT_EQ(r.exit_code, 1) << m.name << ": " << cmd << "\n" << r.output;
      EXPECT_NE(r.output.find(session), std::string::npos) << m.name << ": " << cmd << "\n"
                                                           << r.output;
      EXPECT_NE(r.output.find(m.expect), std::string::npos)
          << m.name << ": " << cmd << "\n" << r.output;
      EXPECT_EQ(r.output.find("--estimator"), std::string::npos) << m.name << ": " << r.output;
      EXPECT_EQ(r.output.find("json.exception"), std::string::npos) << m.name << ": " << r.output;
      EXPECT_LT(seconds, 5.0) << m.name << ": " << cmd;
    }
    EXPECT_TRUE(fs::is_empty(out)) << m.name << ": an output was written";
  }
}

}  // namespace

namespace {

// h5py `python` on a copy of `src` at `file`; the copy is refused by `cmd`
// (FILE in it = the copy) with exit 1, the file named, `expect` said, no
// library text, within 5 s.
void expect_refused(const std::string& src, const std::string& file, const std::string& python,
                    const std::string& cmd, const std::string& expect) {
  fs::copy_file(src, file, fs::copy_options::overwrite_existing);
  if (!python.empty()) {
    const std::string script = file + ".py";
    std::ofstream(script) << "import sys, h5py, numpy as np\nf = h5py.File(sys.argv[1], 'r+')\n"
                          << python << "\nf.close()\n";
    const CommandResult p =
        metrack::test::run_program(std::string(METRACK_H5PY_PYTHON) + " " + script + " " + file);
    ASSERT_EQ(p.exit_code, 0) << file << ": " << p.output;
  }
  std::string line = cmd;
  line.replace(line.find("FILE"), 4, file);
  const auto start = std::chrono::steady_clock::now();
  const CommandResult r = run(line);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 1) << line << "\n" << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << line << "\n" << r.output;
  EXPECT_NE(r.output.find(expect), std::string::npos) << line << "\n" << r.output;
  EXPECT_EQ(r.output.find("json.exception"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("--sensor-channel"), std::string::npos) << r.output;
  EXPECT_LT(seconds, 5.0) << line;
}

}  // namespace

// A calibration set (calibrate --set) whose phase is 1e308, deleted, whose
// reference is infinite (each silently dropped a pair: "7 pairs"), whose
// time_s is resized to 1e12 rows (std::bad_alloc naming no file) or whose
// /set_json lacks a key (nlohmann's text reached the user).
TEST(StoredFilesCheckCli, ADamagedCalibrationSetIsRefusedByName) {
  const metrack::test::TempDir dir;
  ASSERT_EQ(run("simulate --scenario gait --duration 0.35 --out " + dir.file("cs")).exit_code, 0);
  const auto made = run("calibrate --rig " + dir.file("cs/rig.json") + " --train " +
                        dir.file("cs/raw.wav") + ":" + dir.file("cs/reference.tsv") +
                        " --method lm --out " + dir.file("cs.json") + " --set-out " +
                        dir.file("set.h5"));
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const std::string cmd = "calibrate --set FILE --force --out " + dir.file("x.json");
  const std::string phase =
      "p = f['phases_rad/A0-S0']; x = p[()]; x[0, 0] = VALUE; p[...] = x";
  const auto with = [](std::string s, const std::string& v) {
    s.replace(s.find("VALUE"), 5, v);
    return s;
  };
  expect_refused(dir.file("set.h5"), dir.file("phase-1e308.h5"), with(phase, "1e308"), cmd,
                 "/phases_rad/A0-S0[0][0]");
  expect_refused(dir.file("set.h5"), dir.file("phase-deleted.h5"), "del f['phases_rad/A0-S1']",
                 cmd, "/phases_rad/A0-S1 is missing");
  expect_refused(dir.file("set.h5"), dir.file("reference-inf.h5"),
                 "r = f['recordings/000/pairs/A0-S0/reference_m']; x = r[()]; x[0] = np.inf; "
                 "r[...] = x",
                 cmd, "/recordings/000/pairs/A0-S0/reference_m[0]");
  expect_refused(dir.file("set.h5"), dir.file("time-repeated.h5"),
                 "t = f['recordings/000/pairs/A0-S0/time_s']; x = t[()]; x[1] = x[0]; t[...] = x",
                 cmd, "/recordings/000/pairs/A0-S0/time_s[1]");
  expect_refused(dir.file("set.h5"), dir.file("rows-1e12.h5"),
                 "g = f['recordings/000/pairs/A0-S0']; d = g['time_s'][()]; del g['time_s']; "
                 "g.create_dataset('time_s', data=d, maxshape=(None,), chunks=(64,)); "
                 "g['time_s'].resize(10**12, axis=0)",
                 cmd, "time_s declares");
  expect_refused(dir.file("set.h5"), dir.file("no-operator.h5"),
                 "import json; d = json.loads(f['set_json'][()]); del d['operator']; "
                 "del f['set_json']; f['set_json'] = json.dumps(d)",
                 cmd, "operator");
  EXPECT_FALSE(fs::exists(dir.file("x.json")));
}

// A characterization session that is truncated, bit-flipped, foreign or
// declares 1e12 raw rows: `characterize --session` says what is wrong with
// the file, not "--sensor-channel is required".
TEST(StoredFilesCheckCli, ADamagedCharacterizationSessionIsNamedNotAMissingOption) {
  const metrack::test::TempDir dir;
  const std::string valid =
      std::string(METRACK_SOURCE_DIR) + "/tests/fuzz/corpus/characterization_session/finished.h5";
  const std::string cmd = "characterize --session FILE --out " + dir.file("p.json");
  expect_refused(valid, dir.file("raw-1e12.h5"),
                 "f['raw/samples'].resize(10**12, axis=0); f.attrs.modify('frames', np.int64(10**12))",
                 cmd, "/raw/samples declares");
  expect_refused(valid, dir.file("frames-1e12.h5"), "f.attrs.modify('frames', np.int64(10**12))",
                 cmd, "frames");
  // Truncated: the first half of the file.
  {
    std::ifstream in(valid, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir.file("half.bin"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    expect_refused(dir.file("half.bin"), dir.file("truncated.h5"), "", cmd, "truncated");
    // Bit flips across the file's metadata: each is named, whatever it hit.
    for (const std::size_t at : {std::size_t{40}, std::size_t{700}, std::size_t{2100}}) {
      std::string flipped = bytes;
      flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
      const std::string name = dir.file("flip" + std::to_string(at) + ".bin");
      std::ofstream(name, std::ios::binary) << flipped;
      const std::string file = dir.file("flip" + std::to_string(at) + ".h5");
      fs::copy_file(name, file, fs::copy_options::overwrite_existing);
      std::string line = cmd;
      line.replace(line.find("FILE"), 4, file);
      const CommandResult r = run(line);
      if (r.exit_code == 0) continue;  // a flip that left the file readable
      EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
      EXPECT_EQ(r.output.find("--sensor-channel"), std::string::npos) << r.output;
    }
  }
  // Foreign: an HDF5 file of someone else's.
  const CommandResult made = metrack::test::run_program(
      std::string(METRACK_H5PY_PYTHON) + " -c \"import h5py, numpy as np; h5py.File('" +
      dir.file("foreign.bin") + "', 'w').create_dataset('x', data=np.arange(4.0))\"");
  ASSERT_EQ(made.exit_code, 0) << made.output;
  expect_refused(dir.file("foreign.bin"), dir.file("foreign.h5"), "", cmd, "not a");
  EXPECT_FALSE(fs::exists(dir.file("p.json")));
}

// calibrate's "no pair has at least 27 samples" names the recording.
TEST(StoredFilesCheckCli, TooFewTrainingSamplesNameTheRecording) {
  const metrack::test::TempDir dir;
  ASSERT_EQ(run("simulate --scenario gait --duration 0.2 --out " + dir.file("cs")).exit_code, 0);
  const std::string train = dir.file("cs/raw.wav") + ":" + dir.file("cs/reference.tsv");
  const auto r = run("calibrate --rig " + dir.file("cs/rig.json") + " --train " + train +
                     " --max-distance 0.05 --out " + dir.file("c.json"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("at least 27"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(dir.file("cs/raw.wav")), std::string::npos) << r.output;
}
