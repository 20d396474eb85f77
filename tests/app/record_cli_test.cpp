// Live acquisition through the command line: metrack record on the
// simulated rig, an audio interface (a private PulseAudio null sink) and a
// replay; crash safety (kill -9), faults and bad files, as a user meets them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "core/sim/hardware.h"
#include "io/audio_file.h"
#include "io/rig_json.h"
#include "io/session_h5/session_reader.h"
#include "tests/io/device/pulse_server.h"
#include "tests/support/cli_runner.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::test::run;
using metrack::test::TempDir;
using Clock = std::chrono::steady_clock;
constexpr double kFrameRateHz = 48000.0 / 512.0;  // 93.75

std::int64_t number_before(const std::string& text, const std::string& word) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("([0-9]+) " + word))) return -1;
  return std::stoll(m[1]);
}

// ---------------------------------------------------------------------------
// A 10-minute session as fast as possible: every frame, no overruns.

TEST(RecordCli, TenMinuteSimulatedSessionHoldsEveryFrame) {
  TempDir dir;
  const std::string out = dir.file("ten.h5");
  const auto r = run("record --device sim --fast --duration 600 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(number_before(r.output, "overruns, [0-9.]+ MB"), 0) << r.output;

  const metrack::io::SessionReader reader(out);
  EXPECT_TRUE(reader.closed_cleanly());
  EXPECT_EQ(reader.end_reason(), "duration reached");
  EXPECT_NEAR(static_cast<double>(reader.frame_count()), 600.0 * kFrameRateHz, 1.0);
  EXPECT_EQ(reader.raw_frame_count(), reader.frame_count() * 512);
  const metrack::io::SessionData d = reader.read_all();
  // Every frame, in order, none twice: end samples step by exactly one frame.
  for (std::int64_t k = 0; k < d.frame_count(); ++k)
    ASSERT_EQ(d.end_sample[k], (k + 1) * 512) << "frame " << k;
  // A NaN stand-in (an overrun) would leave a frame without any valid pair.
  std::int64_t frames_without_estimate = 0;
  for (std::int64_t k = 10; k < d.frame_count(); ++k) {
    bool any = false;
    for (const auto& pair : d.distance_m) any |= std::isfinite(pair[k]);
    frames_without_estimate += !any;
  }
  EXPECT_EQ(frames_without_estimate, 0);

  // Other tools read it: h5py (Debian's python3-h5py).
  const std::string py =
      "/usr/bin/python3 -c \"import h5py,sys; f=h5py.File(sys.argv[1],'r'); "
      "print(f['frames/distance_m'].shape[0], f['raw/samples'].shape[1], "
      "f.attrs['format'])\" " +
      out + " 2>&1";
  FILE* p = popen(py.c_str(), "r");
  char buf[256] = {};
  std::string h5py_out;
  while (std::fgets(buf, sizeof buf, p)) h5py_out += buf;
  EXPECT_EQ(pclose(p), 0) << h5py_out;
  EXPECT_EQ(h5py_out, std::to_string(reader.frame_count()) + " 18 metrack-session/1\n");
}

// ---------------------------------------------------------------------------
// kill -9 in the middle of a session loses at most the last second.

TEST(RecordCli, KillNineLosesAtMostOneSecond) {
  TempDir dir;
  const std::string out = dir.file("killed.h5");
  int err_pipe[2];
  ASSERT_EQ(pipe(err_pipe), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    dup2(err_pipe[1], STDERR_FILENO);
    close(err_pipe[0]);
    execl(METRACK_CLI, METRACK_CLI, "record", "--device", "sim", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(err_pipe[1]);
  // The status lines ("record:   3.5 s, 328 frames, ...") come twice a second,
  // the simulated rig runs in real time: the frame count at the kill is the
  // last line's plus the time since it.
  FILE* err = fdopen(err_pipe[0], "r");
  char line[512];
  std::int64_t reported = -1;
  Clock::time_point reported_at;
  const std::regex status_line("record: +[0-9.]+ s, ([0-9]+) frames");
  while (std::fgets(line, sizeof line, err)) {
    std::cmatch m;
    if (std::regex_search(line, m, status_line)) {
      reported = std::stoll(m[1]);
      reported_at = Clock::now();
      if (reported >= static_cast<std::int64_t>(4.0 * kFrameRateHz)) break;
    }
  }
  ASSERT_GT(reported, 0) << "metrack record printed no status";
  std::this_thread::sleep_for(std::chrono::milliseconds(230));  // not on a flush boundary
  const auto killed_at = Clock::now();
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  fclose(err);
  ASSERT_TRUE(WIFSIGNALED(status));

  const double since_report_s = std::chrono::duration<double>(killed_at - reported_at).count();
  const double frames_at_kill = static_cast<double>(reported) + since_report_s * kFrameRateHz;
  const metrack::io::SessionReader reader(out);  // opens at once: no h5clear needed
  EXPECT_TRUE(reader.recovered());
  EXPECT_FALSE(reader.closed_cleanly());
  const double lost_s = (frames_at_kill - static_cast<double>(reader.frame_count())) / kFrameRateHz;
  const double raw_lost_s =
      (frames_at_kill * 512.0 - static_cast<double>(reader.raw_frame_count())) / 48000.0;
  std::printf("  killed at ~%.0f frames; file holds %lld frames (lost %.2f s), raw lost %.2f s\n",
              frames_at_kill, static_cast<long long>(reader.frame_count()), lost_s, raw_lost_s);
  EXPECT_LE(lost_s, 1.0);
  EXPECT_LE(raw_lost_s, 1.0);
  EXPECT_GT(reader.frame_count(), 0);
  // What is there is whole: consecutive frames, readable raw samples.
  const metrack::io::SessionData d = reader.read_all();
  for (std::int64_t k = 0; k < d.frame_count(); ++k) ASSERT_EQ(d.end_sample[k], (k + 1) * 512);
  std::vector<float> raw(512 * 18);
  EXPECT_EQ(reader.read_raw(reader.raw_frame_count() - 512, 512, raw.data()), 512);
}

// ---------------------------------------------------------------------------
// Replay gives, bit for bit, the distances computed while recording.

TEST(RecordCli, ReplayingASessionGivesBitIdenticalDistances) {
  TempDir dir;
  const std::string live = dir.file("live.h5"), replay = dir.file("replay.h5");
  auto r = run("record --device sim --fast --duration 20 --seed 3 --subject P07 --out " + live);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("record --device replay:" + live + " --out " + replay);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("end: end of input"), std::string::npos) << r.output;

  const auto a = metrack::io::SessionReader(live).read_all();
  const auto b = metrack::io::SessionReader(replay).read_all();
  EXPECT_EQ(a.metadata.subject, "P07");
  ASSERT_EQ(a.frame_count(), b.frame_count());
  ASSERT_EQ(a.distance_m.size(), b.distance_m.size());
  std::int64_t finite = 0;
  for (std::size_t p = 0; p < a.distance_m.size(); ++p) {
    // memcmp: the same bits, NaNs of the window-filling frames included.
    EXPECT_EQ(std::memcmp(a.distance_m[p].data(), b.distance_m[p].data(),
                          a.distance_m[p].size() * sizeof(double)),
              0)
        << a.layout.pair_names[p];
    EXPECT_EQ(a.reason[p], b.reason[p]);
    EXPECT_EQ(std::memcmp(a.field_matrix[p].data(), b.field_matrix[p].data(),
                          a.field_matrix[p].size() * sizeof(double)),
              0);
    for (double x : a.distance_m[p]) finite += std::isfinite(x);
    // The replay carries the recorded reference along.
    EXPECT_EQ(std::memcmp(a.reference_distance_m[p].data(), b.reference_distance_m[p].data(),
                          a.reference_distance_m[p].size() * sizeof(double)),
              0);
  }
  EXPECT_GT(finite, 8 * (a.frame_count() - 10));  // not an all-NaN coincidence

  // process --session --phases live re-runs the same engine offline: the same
  // distances (the TSV keeps 7 decimals, 0.1 um).
  const std::string tsv = dir.file("live.tsv");
  r = run("process --session " + live + " --phases live --out " + tsv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(tsv);
  std::string header, row;
  std::getline(in, header);
  std::int64_t k = 3;  // the TSV starts at the first full window (frame 3)
  double worst = 0.0;
  while (std::getline(in, row)) {
    std::istringstream s(row);
    std::string cell;
    std::getline(s, cell, '\t');
    for (std::size_t p = 0; p < a.distance_m.size(); ++p) {
      std::getline(s, cell, '\t');
      const double want = a.distance_m[p][k];
      if (cell == "n/a" || cell == "nan") {
        EXPECT_TRUE(std::isnan(want)) << "frame " << k;
      } else {
        worst = std::max(worst, std::abs(std::stod(cell) - want));
      }
    }
    ++k;
  }
  EXPECT_EQ(k, a.frame_count());
  EXPECT_LT(worst, 1e-7);
}

// A device with more channels than the rig reads (a 32-channel recording of
// the 18-channel simulated rig): the session stores only the rig's 18 (3.5
// instead of 6.1 MB/s of raw samples) and says the device had 32;
// --all-channels stores all 32. Both give the same distances live, replayed
// and processed, bit for bit.
TEST(RecordCli, OnlyTheRigsChannelsAreStoredAndReplayAndProcessIdentically) {
  TempDir dir;
  auto r = run("simulate --scenario gait --duration 3 --seed 5 --out " + dir.file("rec"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  metrack::io::AudioReader in(dir.file("rec/raw.wav"));
  const int channels = in.info().channels;
  ASSERT_EQ(channels, 18);
  const auto frames = static_cast<std::size_t>(in.info().frames);
  std::vector<float> x(frames * channels);
  ASSERT_EQ(in.read(x.data(), in.info().frames), in.info().frames);
  constexpr int kWide = 32;
  std::vector<float> wide(frames * kWide);
  for (std::size_t f = 0; f < frames; ++f)
    for (int c = 0; c < kWide; ++c)  // channels 18-31: something else on the interface
      wide[f * kWide + c] = c < channels ? x[f * channels + c] : 0.25f * std::sin(0.01f * f * c);
  {
    metrack::io::AudioWriter out(dir.file("wide.wav"), kWide, in.info().sample_rate_hz);
    out.write(wide.data(), in.info().frames);
    out.close();
  }
  const std::string rig = dir.file("rec/rig.json");
  const std::string narrow = dir.file("narrow.h5"), all = dir.file("all.h5");
  r = run("record --device replay:" + dir.file("wide.wav") + " --rig " + rig + " --out " + narrow);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("record --device replay:" + dir.file("wide.wav") + " --rig " + rig +
          " --all-channels --out " + all);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const metrack::io::SessionReader n(narrow), w(all);
  EXPECT_EQ(n.layout().input_channels, 18);
  EXPECT_EQ(n.layout().device_input_channels, kWide);
  EXPECT_EQ(w.layout().input_channels, kWide);
  EXPECT_EQ(w.layout().device_input_channels, kWide);
  ASSERT_EQ(n.raw_frame_count(), w.raw_frame_count());
  // The stored columns are the device's first 18, sample for sample.
  std::vector<float> a(static_cast<std::size_t>(n.raw_frame_count()) * 18);
  ASSERT_EQ(n.read_raw(0, n.raw_frame_count(), a.data()), n.raw_frame_count());
  for (std::size_t f = 0; f < frames; f += 997)
    for (int c = 0; c < 18; ++c) ASSERT_EQ(a[f * 18 + c], wide[f * kWide + c]) << f << " " << c;

  // Replays of both, and process --session of both: the distances of the live run.
  const std::string narrow_re = dir.file("narrow-re.h5"), all_re = dir.file("all-re.h5");
  ASSERT_EQ(run("record --device replay:" + narrow + " --out " + narrow_re).exit_code, 0);
  ASSERT_EQ(run("record --device replay:" + all + " --out " + all_re).exit_code, 0);
  const auto live = n.read_all();
  for (const std::string& other : {all, narrow_re, all_re}) {
    const auto b = metrack::io::SessionReader(other).read_all();
    ASSERT_EQ(live.frame_count(), b.frame_count()) << other;
    for (std::size_t p = 0; p < live.distance_m.size(); ++p)
      EXPECT_EQ(std::memcmp(live.distance_m[p].data(), b.distance_m[p].data(),
                            live.distance_m[p].size() * sizeof(double)),
                0)
          << other << " " << live.layout.pair_names[p];
  }
  ASSERT_EQ(run("process --session " + narrow + " --out " + dir.file("n.tsv")).exit_code, 0);
  ASSERT_EQ(run("process --session " + all + " --out " + dir.file("w.tsv")).exit_code, 0);
  EXPECT_EQ(metrack::test::file_bytes(dir.file("n.tsv")),
            metrack::test::file_bytes(dir.file("w.tsv")));
  std::printf("  raw samples: %.2f MB (18 channels) against %.2f MB (32)\n",
              std::filesystem::file_size(narrow) / 1e6, std::filesystem::file_size(all) / 1e6);
  EXPECT_LT(std::filesystem::file_size(narrow), 0.7 * std::filesystem::file_size(all));
}

// The CLI twins of the Review workspace's "Play from here" and annotations:
// process --from/--to reads a session from part-way and writes the rows it
// recorded for those times; annotate adds a note beside the session (never
// into it) and lists the notes.
TEST(RecordCli, ProcessFromPartWayAndAnnotateASession) {
  TempDir dir;
  const std::string s = dir.file("walk.h5");
  auto r = run("record --device sim --fast --duration 8 --out " + s);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto a = metrack::io::SessionReader(s).read_all();
  const std::string bytes = metrack::test::file_bytes(s);

  const std::string tsv = dir.file("part.tsv");
  r = run("process --session " + s + " --from 5 --to 6 --out " + tsv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(tsv);
  std::string header, row;
  std::getline(in, header);
  int rows = 0;
  double worst = 0.0;
  while (std::getline(in, row)) {
    std::istringstream line(row);
    std::string cell;
    std::getline(line, cell, '\t');
    const double t = std::stod(cell);
    EXPECT_GE(t, 5.0);
    EXPECT_LE(t, 6.0);
    const auto it = std::lower_bound(a.time_s.begin(), a.time_s.end(), t - 1e-6);
    ASSERT_NE(it, a.time_s.end());
    const std::size_t k = static_cast<std::size_t>(it - a.time_s.begin());
    for (std::size_t p = 0; p < a.distance_m.size(); ++p) {
      std::getline(line, cell, '\t');
      if (cell == "n/a") {
        EXPECT_TRUE(std::isnan(a.distance_m[p][k]));
      } else {
        worst = std::max(worst, std::abs(std::stod(cell) - a.distance_m[p][k]));
      }
    }
    ++rows;
  }
  EXPECT_NEAR(rows, 93.75, 1.0);
  EXPECT_LT(worst, 1e-7);  // the TSV's 7 decimals

  r = run("annotate --session " + s + " --at 5.5 --duration 0.5 --text 'look here' --author qa");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("annotate --session " + s);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1 annotations"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("look here"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("qa"), std::string::npos) << r.output;
  r = run("annotate --session " + s + " --at 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("give --at and --text"), std::string::npos) << r.output;
  EXPECT_EQ(metrack::test::file_bytes(s), bytes);  // the recording untouched
}

// A calibrated recording stores its calibration; the replay and process
// --session apply it again, so they reproduce the calibrated distances.
TEST(RecordCli, CalibratedSessionCarriesItsCalibrationIntoReplay) {
  TempDir dir;
  auto r = run("simulate --scenario gait --duration 20 --seed 5 --out " + dir.file("train"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string cal = dir.file("cal.json");
  r = run("calibrate --rig " + dir.file("train") + "/rig.json --train " + dir.file("train") +
          "/raw.wav:" + dir.file("train") + "/reference.tsv --method lm --out " + cal);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string plain = dir.file("plain.h5"), calibrated = dir.file("cal.h5"),
                    replay = dir.file("replay.h5");
  r = run("record --device sim --fast --duration 15 --seed 6 --out " + plain);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("record --device sim --fast --duration 15 --seed 6 --calibration " + cal + " --out " +
          calibrated);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("record --device replay:" + calibrated + " --out " + replay);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::ifstream in(cal);
  const std::string cal_text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  const metrack::io::SessionReader c(calibrated), p(plain), rp(replay);
  EXPECT_EQ(c.layout().calibration_json, cal_text);
  EXPECT_EQ(p.layout().calibration_json, "");
  EXPECT_EQ(rp.layout().calibration_json, cal_text);
  const auto dc = c.read_all(), dp = p.read_all(), dr = rp.read_all();
  // The calibration was in effect (the paper's weights move distances by mm)...
  double moved = 0.0;
  for (std::size_t q = 0; q < dc.distance_m.size(); ++q)
    for (std::int64_t k = 0; k < dc.frame_count(); ++k)
      if (std::isfinite(dc.distance_m[q][k]) && std::isfinite(dp.distance_m[q][k]))
        moved = std::max(moved, std::abs(dc.distance_m[q][k] - dp.distance_m[q][k]));
  EXPECT_GT(moved, 1e-3);
  // ... and the replay reproduces it bit for bit.
  for (std::size_t q = 0; q < dc.distance_m.size(); ++q)
    EXPECT_EQ(std::memcmp(dc.distance_m[q].data(), dr.distance_m[q].data(),
                          dc.distance_m[q].size() * sizeof(double)),
              0)
        << dc.layout.pair_names[q];
}

// The causal precise estimator (issue 13): chosen with --estimator, stored in
// the session, reproduced by a replay, closer to the simulator's truth on
// ideal hardware (the slope fit removes the carriers' leakage); a bad name
// is refused by name.
TEST(RecordCli, ThePreciseEstimatorIsStoredInTheSessionAndReplayedWithIt) {
  TempDir dir;
  const std::string paper = dir.file("paper.h5"), precise = dir.file("precise.h5"),
                    replay = dir.file("replay.h5");
  const std::string sim = "record --device sim --fast --duration 10 --imperfections none --no-raw";
  auto r = run(sim + " --out " + paper);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(sim + " --estimator precise --out " + precise);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("record --device sim --fast --duration 10 --imperfections none --out " +
          dir.file("raw.h5") + " --estimator precise");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("record --device replay:" + dir.file("raw.h5") + " --no-raw --out " + replay);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const metrack::io::SessionReader a(paper), b(precise), c(replay), raw(dir.file("raw.h5"));
  EXPECT_EQ(a.layout().estimator, "paper");
  EXPECT_EQ(b.layout().estimator, "precise");
  EXPECT_EQ(c.layout().estimator, "precise");
  ASSERT_EQ(a.frame_count(), b.frame_count());
  const auto da = a.read_all(), db = b.read_all(), dc = c.read_all(), draw = raw.read_all();
  EXPECT_EQ(db.end_sample, da.end_sample);
  const auto mae = [](const metrack::io::SessionData& d) {
    double sum = 0.0;
    int n = 0;
    for (std::size_t q = 0; q < d.distance_m.size(); ++q)
      for (std::int64_t k = 0; k < d.frame_count(); ++k)
        if (std::isfinite(d.distance_m[q][k]) && std::isfinite(d.reference_distance_m[q][k])) {
          sum += std::abs(d.distance_m[q][k] - d.reference_distance_m[q][k]);
          ++n;
        }
    return n > 0 ? sum / n : std::nan("");
  };
  EXPECT_LT(mae(db), 0.5 * mae(da)) << "paper " << mae(da) << " m, precise " << mae(db) << " m";
  // The replay took the session's estimator and gives its distances.
  for (std::size_t q = 0; q < dc.distance_m.size(); ++q)
    EXPECT_EQ(std::memcmp(dc.distance_m[q].data(), draw.distance_m[q].data(),
                          dc.distance_m[q].size() * sizeof(double)),
              0)
        << dc.layout.pair_names[q];

  // Offline, process takes the session's estimator too (its zero-phase form).
  r = run("process --session " + dir.file("raw.h5") + " --out " + dir.file("own.tsv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("process --session " + dir.file("raw.h5") + " --estimator precise --out " +
          dir.file("precise.tsv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("process --session " + dir.file("raw.h5") + " --estimator paper --out " +
          dir.file("paper.tsv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto text = [](const std::string& path) {
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(text(dir.file("own.tsv")), text(dir.file("precise.tsv")));
  EXPECT_NE(text(dir.file("own.tsv")), text(dir.file("paper.tsv")));

  r = run(sim + " --estimator fancy --out " + dir.file("bad.h5"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--estimator fancy"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.h5")));
}

// ---------------------------------------------------------------------------
// Faults: each ends the recording with one clear message and a valid file.

TEST(RecordCli, DeviceFailingMidStreamEndsTheSessionCleanly) {
  TempDir dir;
  const std::string out = dir.file("failed.h5");
  const auto r = run("record --device sim --fast --duration 60 --sim-fail-after 5 --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("the recording ended early"), std::string::npos) << r.output;
  const metrack::io::SessionReader reader(out);
  EXPECT_TRUE(reader.closed_cleanly());
  EXPECT_NE(reader.end_reason().find("fail"), std::string::npos) << reader.end_reason();
  EXPECT_NE(r.output.find(reader.end_reason()), std::string::npos) << r.output;
  // Everything the device delivered before it failed is in the file.
  // The sim delivers 512-sample blocks until it has passed 5 s = 240000
  // samples: 469 blocks, each a frame.
  EXPECT_EQ(reader.frame_count(), 469);
  EXPECT_EQ(reader.raw_frame_count(), 469 * 512);
}

class SmallFilesystem : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root (CI runs as root)";
    ASSERT_EQ(mount("tmpfs", dir_.path().c_str(), "tmpfs", 0, "size=120m"), 0)
        << std::strerror(errno);
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) umount2(dir_.path().c_str(), MNT_DETACH);
  }
  TempDir dir_;
  bool mounted_ = false;
};

TEST_F(SmallFilesystem, DiskFillingUpEndsTheRecordingBeforeItIsFull) {
  // 120 MB, keep 64 MB free: ~56 MB of raw samples (~18 s) fit.
  const std::string out = dir_.file("full.h5");
  const auto r = run("record --device sim --fast --duration 120 --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("disk full"), std::string::npos) << r.output;
  const auto space = std::filesystem::space(dir_.path());
  EXPECT_GT(space.available, 32ull << 20) << "the disk was allowed to fill up";
  const metrack::io::SessionReader reader(out);
  EXPECT_TRUE(reader.closed_cleanly());
  EXPECT_EQ(reader.end_reason().rfind("disk full", 0), 0u) << reader.end_reason();
  EXPECT_GT(reader.frame_count(), static_cast<std::int64_t>(5 * kFrameRateHz));
  EXPECT_LT(reader.frame_count(), static_cast<std::int64_t>(60 * kFrameRateHz));
  EXPECT_EQ(reader.raw_frame_count(), reader.frame_count() * 512);
}

TEST_F(SmallFilesystem, NoHeadroomStillLeavesAReadableFile) {
  // With no free-space margin the writer meets ENOSPC itself: the file keeps
  // every row flushed before, and says it was not closed cleanly.
  const std::string out = dir_.file("enospc.h5");
  const auto r = run("record --device sim --fast --duration 120 --min-free-mb 0 --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find(out), std::string::npos) << r.output;
  const metrack::io::SessionReader reader(out);
  EXPECT_GT(reader.frame_count(), static_cast<std::int64_t>(5 * kFrameRateHz));
  const auto d = reader.read_all();
  EXPECT_EQ(d.end_sample.back(), d.frame_count() * 512);
}

// The summary of a recording that the disk ended says what the file holds:
// its frame count read back from the file (a write error rolls the file back
// to its last complete flush, below what the engine handled), the system's
// reason without HDF5's driver text, and "not closed cleanly" only for a file
// that does not record its closing.
void expect_summary_matches_file(const std::string& out, const std::string& output) {
  const metrack::io::SessionReader reader(out);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(output, m, std::regex("wrote [^:]+: ([0-9]+) frames"))) << output;
  EXPECT_EQ(std::stoll(m[1]), reader.frame_count()) << output;
  for (const char* internal : {"HDF5", "bytes actually written", "buf = 0x", "file descriptor"})
    EXPECT_EQ(output.find(internal), std::string::npos) << internal << "\n" << output;
  EXPECT_EQ(reader.end_reason().find("HDF5"), std::string::npos) << reader.end_reason();
  if (!reader.closed_utc().empty() && !reader.recovered()) {
    EXPECT_EQ(output.find("not closed cleanly"), std::string::npos) << output;
  }
}

TEST_F(SmallFilesystem, TheSummaryOfAFullDiskSaysWhatTheFileHolds) {
  for (const std::string margin : {"0", "64"}) {
    const std::string out = dir_.file("full-" + margin + ".h5");
    const auto r =
        run("record --device sim --fast --duration 120 --min-free-mb " + margin + " --out " + out);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("disk full"), std::string::npos) << r.output;
    expect_summary_matches_file(out, r.output);
    std::filesystem::remove(out);
  }
}

TEST(RecordCli, TruncatedAndForeignHdf5FilesAreRefusedByName) {
  TempDir dir;
  const std::string good = dir.file("good.h5");
  auto r = run("record --device sim --fast --duration 5 --out " + good);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Truncated: the first half of a good session.
  const std::string cut = dir.file("cut.h5");
  std::filesystem::copy_file(good, cut);
  std::filesystem::resize_file(cut, std::filesystem::file_size(good) / 2);
  // Foreign: an HDF5 file that is no metrack session.
  const std::string foreign = dir.file("foreign.h5");
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"import h5py; h5py.File('" + foreign +
                         "','w').create_dataset('x', data=[1,2,3])\"")
                            .c_str()),
            0);
  // Not HDF5 at all.
  const std::string text = dir.file("text.h5");
  std::ofstream(text) << "hello\n";

  for (const std::string& bad : {cut, foreign, text}) {
    for (const std::string& cmd :
         {"process --session " + bad + " --out " + dir.file("d.tsv"),
          "record --device replay:" + bad + " --out " + dir.file("x.h5")}) {
      r = run(cmd);
      EXPECT_NE(r.exit_code, 0) << cmd;
      EXPECT_NE(r.output.find(bad), std::string::npos) << cmd << "\n" << r.output;
      EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
      EXPECT_FALSE(std::filesystem::exists(dir.file("x.h5")));
    }
  }
  EXPECT_NE(run("process --session " + foreign + " --out " + dir.file("d.tsv"))
                .output.find("not a metrack session"),
            std::string::npos);
  EXPECT_NE(run("process --session " + text + " --out " + dir.file("d.tsv"))
                .output.find("not an HDF5 file"),
            std::string::npos);
}

TEST(RecordCli, NeverOverwritesAndNamesBadSources) {
  TempDir dir;
  const std::string out = dir.file("s.h5");
  std::ofstream(out) << "precious";
  auto r = run("record --device sim --fast --duration 1 --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("never overwrites"), std::string::npos) << r.output;
  std::ifstream in(out);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");

  r = run("record --device tape --duration 1 --out " + dir.file("t.h5"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--device tape: unknown source"), std::string::npos) << r.output;
  r = run("record --device portaudio --duration 1 --out " + dir.file("t.h5"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("needs --rig"), std::string::npos) << r.output;
  r = run("record --device replay:" + dir.file("none.wav") + " --out " + dir.file("t.h5"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no such file"), std::string::npos) << r.output;

  // A session recorded without raw samples has nothing to replay.
  const std::string noraw = dir.file("noraw.h5");
  r = run("record --device sim --fast --duration 2 --no-raw --out " + noraw);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(metrack::io::SessionReader(noraw).raw_frame_count(), 0);
  EXPECT_GT(metrack::io::SessionReader(noraw).frame_count(), 180);
  r = run("process --session " + noraw + " --out " + dir.file("d.tsv"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no raw samples"), std::string::npos) << r.output;
}

// Unconnected shunt inputs: `record` used to write 5 s with exit 0 and no
// word. Now each coil alarm is printed as it starts, naming the coil, its
// output and its shunt input, and summed up per coil at the end.
TEST(RecordCli, AnUnconnectedShuntIsPrintedAsItHappensAndSummedUp) {
  TempDir dir;
  const auto sim = run("simulate --scenario gait --duration 3 --out " + dir.file("rec"));
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  metrack::io::AudioReader in(dir.file("rec/raw.wav"));
  const int channels = in.info().channels;
  std::vector<float> x(static_cast<std::size_t>(in.info().frames) * channels);
  ASSERT_EQ(in.read(x.data(), in.info().frames), in.info().frames);
  for (std::size_t i = 13; i < x.size(); i += static_cast<std::size_t>(channels)) x[i] = 0.0f;
  {
    metrack::io::AudioWriter out(dir.file("open.wav"), channels, in.info().sample_rate_hz);
    out.write(x.data(), in.info().frames);
    out.close();
  }
  const auto r = run("record --device replay:" + dir.file("open.wav") + " --rig " +
                     dir.file("rec/rig.json") + " --out " + dir.file("open.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("record: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("coil alarm: A0.y (output 1, shunt input 13)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("warning: coil A0.y (output 1, shunt input 13): in alarm in"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("A0.x"), std::string::npos) << r.output;  // only the open one
}

}  // namespace
