// The process job's promises about files (issue 9): an interrupted run writes
// nothing and leaves an earlier output as it was; outputs are refused before
// any work; the distances do not depend on --phases.
#include "io/jobs/process.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <stop_token>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/estimator/spectral_wiener.h"
#include "io/acquisition/acquisition.h"
#include "io/calibration_json.h"
#include "io/distances_tsv.h"
#include "io/jobs/calibrate.h"
#include "io/jobs/evaluate.h"
#include "io/jobs/process_batch.h"
#include "io/jobs/simulate.h"
#include "io/reference_tsv.h"
#include "io/rig_json.h"
#include "tests/support/files.h"
#include "tests/support/pose_study.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

namespace fs = std::filesystem;

class ProcessJob : public ::testing::Test {
 protected:
  void SetUp() override {
    SimulateOptions s;
    s.duration_s = 3.0;
    s.out_dir = dir_.file("rec");
    run_simulate(s);
  }
  ProcessOptions options(const std::string& out) const {
    ProcessOptions o;
    o.rig_path = dir_.file("rec/rig.json");
    o.audio_path = dir_.file("rec/raw.wav");
    o.out_path = out;
    return o;
  }
  // `estimator` on a simulated recording, into <name>-<estimator>.tsv.
  ProcessOptions estimator_options(const SimulateResult& sim, const std::string& name,
                                   const char* estimator) const {
    ProcessOptions o;
    o.rig_path = sim.rig_path;
    o.audio_path = sim.audio_path;
    o.estimator = estimator;
    o.out_path = dir_.file(name + "-" + o.estimator + ".tsv");
    return o;
  }
  std::size_t files_in(const std::string& folder) const {
    return static_cast<std::size_t>(
        std::distance(fs::directory_iterator(folder), fs::directory_iterator{}));
  }
  test::TempDir dir_;
};

TEST_F(ProcessJob, AnInterruptedRunWritesNothingAndKeepsTheOldOutput) {
  const std::string out = dir_.file("d.tsv");
  ProcessOptions o = options(out);
  // No earlier file: none appears.
  // A stop requested after the job's third progress report, as Ctrl-C or the
  // studio's Cancel would.
  int calls = 0;
  std::stop_source stop;
  const auto cancel_soon = [&] {
    stop = std::stop_source();
    calls = 0;
    return JobContext(stop.get_token(), [&](double) {
      if (++calls == 3) stop.request_stop();
    });
  };
  EXPECT_TRUE(run_process(o, cancel_soon()).cancelled);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(files_in(dir_.path().string()), 1u);  // rec/ only: no temporary file left
  // An earlier file, replaced with --force: an interrupted run keeps it.
  std::ofstream(out) << "earlier results\n";
  o.force = true;
  EXPECT_TRUE(run_process(o, cancel_soon()).cancelled);
  EXPECT_EQ(test::file_bytes(out), "earlier results\n");
  EXPECT_EQ(files_in(dir_.path().string()), 2u);
  // A complete run replaces it.
  const ProcessReport r = run_process(o);
  EXPECT_FALSE(r.cancelled);
  EXPECT_EQ(test::file_bytes(out).rfind("time_s\tA0-S0", 0), 0u);
}

TEST_F(ProcessJob, OutputsAreCheckedBeforeAnyWork) {
  const std::string out = dir_.file("d.tsv");
  std::ofstream(out) << "keep\n";
  ProcessOptions o = options(out);
  int calls = 0;
  const std::string msg =
      test::error_message([&] { run_process(o, JobContext({}, [&](double) { ++calls; })); });
  EXPECT_NE(msg.find("exists"), std::string::npos) << msg;
  EXPECT_EQ(calls, 0);  // refused before reading a sample
  o.out_path = dir_.file("new.tsv");
  o.pose_out_path = dir_.file("./new.tsv");
  EXPECT_NE(test::error_message([&] { run_process(o); }).find("the same file as --out"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_.file("new.tsv")));
}

// Issue 9: "--phases offline and --phases live gave byte-identical TSVs". They
// must: an uncalibrated distance is sign-free, so learned phases cannot change it.
// A rig file that is not the recording's (here: every carrier 1 kHz off, so
// no coil current is found): every estimate is n/a, which is no result. The
// run is refused naming the recording, and no table of n/a is left behind.
TEST_F(ProcessJob, ARecordingInWhichNoPairIsEverValidIsRefused) {
  nlohmann::json rig = nlohmann::json::parse(test::file_bytes(dir_.file("rec/rig.json")));
  for (auto& a : rig["actuators"])
    for (auto& c : a["coils"]) c["frequency_hz"] = c["frequency_hz"].get<double>() + 1000.0;
  std::ofstream(dir_.file("other-rig.json")) << rig.dump(2);
  ProcessOptions o = options(dir_.file("d.tsv"));
  o.rig_path = dir_.file("other-rig.json");
  try {
    run_process(o);
    FAIL() << "an all-n/a run was accepted";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("raw.wav"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no pair gave a valid estimate"), std::string::npos) << msg;
    EXPECT_NE(msg.find("coil silent"), std::string::npos) << msg;
  }
  EXPECT_FALSE(fs::exists(dir_.file("d.tsv")));
  // The recording with its own rig gives estimates.
  EXPECT_NO_THROW(run_process(options(dir_.file("d.tsv"))));
}

TEST_F(ProcessJob, PhasesChangeNoOutput) {
  ProcessOptions a = options(dir_.file("offline.tsv"));
  ProcessOptions b = options(dir_.file("live.tsv"));
  b.phases = "live";
  run_process(a);
  run_process(b);
  EXPECT_EQ(test::file_bytes(a.out_path), test::file_bytes(b.out_path));
}

TEST_F(ProcessJob, APoseNeedsTheRigsPhases) {
  ProcessOptions o = options(dir_.file("d.tsv"));
  o.pose_out_path = dir_.file("pose.tsv");
  EXPECT_NE(test::error_message([&] { run_process(o); }).find("has absolute element phases"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(o.out_path));
  EXPECT_FALSE(fs::exists(o.pose_out_path));
}

// --from seeks (reading starts a pre-roll before it, on the frame grid) and
// --to stops reading: the rows are those the whole run writes for the same
// times, to the TSV's precision. The studio's "play from here" starts its
// replay the same way (Acquisition test).
TEST_F(ProcessJob, FromAndToGiveTheWholeRunsRowsForThatTime) {
  ProcessOptions whole = options(dir_.file("whole.tsv"));
  run_process(whole);
  ProcessOptions part = options(dir_.file("part.tsv"));
  part.from_s = 1.7;
  part.to_s = 2.4;
  const ProcessReport r = run_process(part);
  const DistanceTable a = read_distances_tsv(whole.out_path);
  const DistanceTable b = read_distances_tsv(part.out_path);
  ASSERT_EQ(a.pairs, b.pairs);
  std::size_t first = 0;
  while (first < a.time_s.size() && a.time_s[first] < 1.7) ++first;
  std::size_t count = 0;
  while (first + count < a.time_s.size() && a.time_s[first + count] <= 2.4) ++count;
  ASSERT_EQ(b.time_s.size(), count);
  EXPECT_EQ(r.frames, static_cast<std::int64_t>(count));
  EXPECT_NEAR(count, 0.7 * 93.75, 1.0);
  EXPECT_LT(r.duration_s, 1.2);  // read 0.7 s plus the pre-roll, not 3 s
  for (std::size_t k = 0; k < count; ++k) {
    EXPECT_DOUBLE_EQ(b.time_s[k], a.time_s[first + k]);
    for (std::size_t p = 0; p < a.pairs.size(); ++p)
      EXPECT_NEAR(b.distance_m[p][k], a.distance_m[p][first + k], 1e-7)
          << a.pairs[p] << " at " << b.time_s[k];
  }
  // Times that cannot be: named, nothing written.
  ProcessOptions bad = options(dir_.file("bad.tsv"));
  bad.from_s = 3.5;
  EXPECT_NE(test::error_message([&] { run_process(bad); }).find("past the end"), std::string::npos);
  bad.from_s = 2.0;
  bad.to_s = 1.0;
  EXPECT_NE(test::error_message([&] { run_process(bad); }).find("is after --to"),
            std::string::npos);
  bad.from_s = -1.0;
  bad.to_s.reset();
  EXPECT_NE(test::error_message([&] { run_process(bad); }).find(">= 0"), std::string::npos);
  EXPECT_FALSE(fs::exists(bad.out_path));
}

// Several recordings at once (process --jobs): each output is byte for byte
// the one-at-a-time run's, whatever the order the workers took them in; one
// damaged recording fails alone; outputs that collide or replace an input are
// refused before any work.
TEST_F(ProcessJob, ABatchGivesEachRecordingsOwnBytesAndRefusesCollisions) {
  for (int seed = 2; seed <= 3; ++seed) {
    SimulateOptions s;
    s.duration_s = 2.0;
    s.seed = static_cast<std::uint64_t>(seed);
    s.out_dir = dir_.file("rec" + std::to_string(seed));
    run_simulate(s);
  }
  EXPECT_EQ(expand_output_pattern("out/{parent}-{stem}.tsv", dir_.file("rec2/raw.wav")),
            "out/rec2-raw.tsv");
  EXPECT_EQ(expand_output_pattern("{dir}/d.tsv", "a/b/raw.wav"), "a/b/d.tsv");
  EXPECT_EQ(expand_output_pattern("{name}.tsv", "raw.wav"), "raw.wav.tsv");
  EXPECT_THROW(expand_output_pattern("{nope}.tsv", "raw.wav"), metrack::Error);
  EXPECT_FALSE(is_output_pattern("d.tsv"));

  std::vector<ProcessOptions> runs;
  for (const char* rec : {"rec", "rec2", "rec3"}) {
    ProcessOptions o = options("");
    o.audio_path = dir_.file(std::string(rec) + "/raw.wav");
    o.out_path = expand_output_pattern(dir_.file("{parent}.tsv"), o.audio_path);
    runs.push_back(o);
  }
  // A damaged one among them: a truncated copy.
  {
    const std::string bytes = test::file_bytes(dir_.file("rec2/raw.wav"));
    fs::create_directories(dir_.file("bad"));
    std::ofstream(dir_.file("bad/raw.wav"), std::ios::binary) << bytes.substr(0, bytes.size() / 3);
    ProcessOptions o = options(dir_.file("bad.tsv"));
    o.audio_path = dir_.file("bad/raw.wav");
    runs.push_back(o);
  }
  const auto results = run_process_batch(runs, 2);
  ASSERT_EQ(results.size(), 4u);
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(results[i].ok) << results[i].error;
    ProcessOptions alone = runs[i];
    alone.out_path = dir_.file("alone" + std::to_string(i) + ".tsv");
    run_process(alone);
    EXPECT_EQ(test::file_bytes(runs[i].out_path), test::file_bytes(alone.out_path)) << i;
  }
  EXPECT_FALSE(results[3].ok);
  EXPECT_NE(results[3].error.find("bad/raw.wav"), std::string::npos) << results[3].error;
  EXPECT_FALSE(fs::exists(dir_.file("bad.tsv")));

  // Two runs onto one file, or an output onto an input: refused, nothing run.
  std::vector<ProcessOptions> clash = {runs[0], runs[1]};
  clash[1].out_path = clash[0].out_path = dir_.file("same.tsv");
  EXPECT_NE(test::error_message([&] { run_process_batch(clash, 2); }).find("would both write"),
            std::string::npos);
  clash[1].out_path = runs[0].audio_path;
  EXPECT_NE(test::error_message([&] { run_process_batch(clash, 2); }).find("is an input"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_.file("same.tsv")));
}

// --estimator precise (issue 13): the same ratios smoothed zero-phase over
// frames before the distance. Against the simulator's truth (evaluate with
// its reference) it is closer than the paper's estimator on the same
// recording, with the noise of the hardware alone and with all of its
// imperfections; a range gives the whole run's rows.
TEST_F(ProcessJob, ThePreciseEstimatorIsCloserToTheTruthThanThePapers) {
  for (const char* imperfections : {"noise-only", "default"}) {
    SimulateOptions s;
    s.duration_s = 10.0;
    s.imperfections = imperfections;
    s.out_dir = dir_.file(std::string("walk-") + imperfections);
    const auto sim = run_simulate(s);
    double mae[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      const ProcessOptions o = estimator_options(sim, imperfections, k == 0 ? "paper" : "precise");
      const ProcessReport r = run_process(o);
      EXPECT_EQ(r.frames, 934);  // every full window, both ways
      EvaluateOptions e;
      e.rig_path = sim.rig_path;
      e.distances_path = o.out_path;
      e.reference_path = sim.reference_path;
      mae[k] = run_evaluate(e).summary.mean_mae_m;
    }
    // noise-only: the smoothing and the spectral stage remove most of the
    // noise the 40 ms window passes (issue 13's target: at most half the
    // paper's error); default: the biases of the uncalibrated hardware
    // remain, the noise goes.
    EXPECT_LT(mae[1], (std::string(imperfections) == "noise-only" ? 0.5 : 0.97) * mae[0])
        << imperfections << ": paper " << mae[0] << " m, precise " << mae[1] << " m";
  }
  // A range: the whole precise run's rows for those times.
  ProcessOptions part;
  part.rig_path = dir_.file("walk-default/rig.json");
  part.audio_path = dir_.file("walk-default/raw.wav");
  part.estimator = "precise";
  part.from_s = 4.0;
  part.to_s = 6.0;
  part.out_path = dir_.file("part.tsv");
  run_process(part);
  const DistanceTable a = read_distances_tsv(dir_.file("default-precise.tsv"));
  const DistanceTable b = read_distances_tsv(part.out_path);
  ASSERT_GT(b.time_s.size(), 180u);
  std::size_t first = 0;
  while (a.time_s[first] < 4.0) ++first;
  for (std::size_t k = 0; k < b.time_s.size(); ++k) {
    ASSERT_DOUBLE_EQ(b.time_s[k], a.time_s[first + k]);
    for (std::size_t p = 0; p < a.pairs.size(); ++p)
      EXPECT_NEAR(b.distance_m[p][k], a.distance_m[p][first + k], 1e-7) << p << " " << b.time_s[k];
  }
}

// A static posture with the hardware's noise (issue 13): the precise
// estimator's spectral stage sees no motion in the spectrum and takes the
// noise out; each pair's standard deviation over the 10 s drops at least 2x
// (the target), and its mean stays where the paper's is.
TEST_F(ProcessJob, AStaticPostureIsAtLeastTwiceAsSteadyWithThePreciseEstimator) {
  SimulateOptions s;
  s.scenario = "static";
  s.duration_s = 10.0;
  s.imperfections = "noise-only";
  s.out_dir = dir_.file("static");
  const auto sim = run_simulate(s);
  DistanceTable t[2];
  for (int k = 0; k < 2; ++k) {
    const ProcessOptions o = estimator_options(sim, "static", k == 0 ? "paper" : "precise");
    run_process(o);
    t[k] = read_distances_tsv(o.out_path);
  }
  const auto mean_sd = [](const std::vector<double>& v) {
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (const double x : v)
      if (std::isfinite(x)) {
        sum += x;
        sum2 += x * x;
        ++n;
      }
    const double mean = sum / n;
    return std::pair{mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean))};
  };
  ASSERT_EQ(t[0].pairs, t[1].pairs);
  for (std::size_t p = 0; p < t[0].pairs.size(); ++p) {
    const auto [mean_paper, sd_paper] = mean_sd(t[0].distance_m[p]);
    const auto [mean_precise, sd_precise] = mean_sd(t[1].distance_m[p]);
    EXPECT_LT(sd_precise, 0.5 * sd_paper) << t[0].pairs[p];
    EXPECT_NEAR(mean_precise, mean_paper, 3.0 * sd_paper / std::sqrt(10.0)) << t[0].pairs[p];
  }
}

// Median over the pairs of each pair's median position error (m) of a pose
// TSV against the simulator's truth: the sensor's centre in the actuator's
// frame, hemisphere +x, the actuator's orientation interpolated (slerp)
// between the 200 Hz reference samples.
double median_pose_error_m(const std::string& pose_path, const std::string& reference_path,
                           int* posed_pairs) {
  const ReferenceTrack ref = read_reference_tsv(reference_path);
  std::ifstream in(pose_path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, '\t');)
      v.push_back(f == "n/a" ? std::nan("") : std::stod(f));
    rows.push_back(v);
  }
  std::vector<double> times;
  for (const auto& r : rows) times.push_back(r[0]);
  const auto orientation = [&](int node, double t) {
    const auto& ts = ref.time_s;
    const auto k = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
    const std::size_t hi = std::min(k, ts.size() - 1), lo = hi == 0 ? 0 : hi - 1;
    const double u = hi == lo ? 0.0 : (t - ts[lo]) / (ts[hi] - ts[lo]);
    return ref.orientations[node][lo].slerp(u, ref.orientations[node][hi]).toRotationMatrix();
  };
  std::vector<double> per_pair;
  *posed_pairs = 0;
  int p = 0;
  for (const char* a : {"A0", "A1"})
    for (const char* s : {"S0", "S1", "S2", "S3"}) {
      const int na = ref.node_index(a), ns = ref.node_index(s);
      const auto pa = interpolate_positions(ref, na, times),
                 ps = interpolate_positions(ref, ns, times);
      std::vector<double> err;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const Eigen::Vector3d got(rows[k][1 + 8 * p], rows[k][2 + 8 * p], rows[k][3 + 8 * p]);
        if (!got.allFinite() || !pa[k].allFinite() || !ps[k].allFinite()) continue;
        Eigen::Vector3d truth = orientation(na, times[k]).transpose() * (ps[k] - pa[k]);
        if (truth.x() < 0) truth = -truth;
        err.push_back((got - truth).norm());
      }
      ++p;
      if (err.size() < rows.size() / 2) continue;  // posed in too few frames to compare
      ++*posed_pairs;
      std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
      per_pair.push_back(err[err.size() / 2]);
    }
  std::nth_element(per_pair.begin(), per_pair.begin() + per_pair.size() / 2, per_pair.end());
  return per_pair.empty() ? std::nan("") : per_pair[per_pair.size() / 2];
}

// --estimator precise --pose-out: each pair's pose from the smoothed ratios.
// Against the simulator's truth it is several times closer than the paper's
// per-frame pose on ideal hardware (the slope fit removes the leakage of the
// moving carriers: 4.8 -> 1.2 mm on 20 s of this gait), and closer with the
// hardware's noise (the smoothing: 13.9 -> 8.3 mm).
TEST_F(ProcessJob, PrecisePosesAreCloserToTheTruthThanThePapers) {
  for (const char* imperfections : {"none", "noise-only"}) {
    SimulateOptions s;
    s.duration_s = 10.0;
    s.imperfections = imperfections;
    s.rig_phases = true;
    s.out_dir = dir_.file(std::string("pose-") + imperfections);
    const auto sim = run_simulate(s);
    double error_m[2] = {0, 0};
    int posed[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      ProcessOptions o = estimator_options(sim, std::string("pose-") + imperfections,
                                           k == 0 ? "paper" : "precise");
      o.pose_out_path = dir_.file(std::string(imperfections) + "-" + o.estimator + "-pose.tsv");
      const ProcessReport r = run_process(o);
      EXPECT_EQ(r.frames, 934);
      EXPECT_GT(r.pose_frames, 900);
      error_m[k] = median_pose_error_m(o.pose_out_path, sim.reference_path, &posed[k]);
    }
    EXPECT_GE(posed[1], posed[0]) << imperfections;
    EXPECT_LT(error_m[1], (std::string(imperfections) == "none" ? 0.5 : 0.8) * error_m[0])
        << imperfections << ": paper " << error_m[0] << " m, precise " << error_m[1] << " m";
  }
}

// The knee pairs' precise poses through the job (the noise-weighted fit of the smoothed ratios,
// docs/dev/architecture.md#pose-bound) against the reference's positions and quaternions: with
// noise only, median angle <= 2 degrees, median position error <= 5 mm, posed in >= 99 % of frames.
TEST_F(ProcessJob, PrecisePosesOfTheKneePairsMeetTheNoiseTargets) {
  SimulateOptions s;
  s.duration_s = 20.0;
  s.imperfections = "noise-only";
  s.rig_phases = true;
  s.out_dir = dir_.file("knee");
  const auto sim = run_simulate(s);
  ProcessOptions o = estimator_options(sim, "knee", "precise");
  o.pose_out_path = dir_.file("knee-pose.tsv");
  run_process(o);
  const ReferenceTrack ref = read_reference_tsv(sim.reference_path);
  std::ifstream in(o.pose_out_path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, '\t');) v.push_back(f == "n/a" ? std::nan("") : std::stod(f));
    rows.push_back(v);
  }
  std::vector<double> times;
  for (const auto& r : rows) times.push_back(r[0]);
  const auto orientation = [&](int node, double t) {
    const auto& ts = ref.time_s;
    const auto k = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
    const std::size_t hi = std::min(k, ts.size() - 1), lo = hi == 0 ? 0 : hi - 1;
    const double u = hi == lo ? 0.0 : (t - ts[lo]) / (ts[hi] - ts[lo]);
    return ref.orientations[node][lo].slerp(u, ref.orientations[node][hi]).toRotationMatrix();
  };
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  // A0 on the right shank with S1 on the right thigh (pair 1), A1 with S0 (pair 4).
  for (const auto& [p, a, sn] : {std::tuple{1, "A0", "S1"}, std::tuple{4, "A1", "S0"}}) {
    const int na = ref.node_index(a), ns = ref.node_index(sn);
    const auto pa = interpolate_positions(ref, na, times), ps = interpolate_positions(ref, ns, times);
    std::vector<double> angle_deg, position_mm;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Eigen::Vector3d got(rows[k][1 + 8 * p], rows[k][2 + 8 * p], rows[k][3 + 8 * p]);
      if (!got.allFinite()) continue;
      const Eigen::Matrix3d ra = orientation(na, times[k]);
      Eigen::Vector3d truth = ra.transpose() * (ps[k] - pa[k]);
      if (truth.x() < 0) truth = -truth;
      position_mm.push_back(1e3 * (got - truth).norm());
      const Eigen::Quaterniond q(rows[k][4 + 8 * p], rows[k][5 + 8 * p], rows[k][6 + 8 * p], rows[k][7 + 8 * p]);
      const Eigen::Matrix3d want = ra.transpose() * orientation(ns, times[k]);
      angle_deg.push_back(Eigen::AngleAxisd(q.toRotationMatrix().transpose() * want).angle() * 180.0 / 3.14159265358979);
    }
    ASSERT_GE(angle_deg.size(), 0.99 * rows.size()) << a << "-" << sn;
    EXPECT_LE(median(angle_deg), 2.0) << a << "-" << sn;
    EXPECT_LE(median(position_mm), 5.0) << a << "-" << sn;
  }
}

// A calibration's pose map (calibration JSON version 2) poses its pair in `process --pose-out`
// although the pair's phases are the calibration's: the default imperfections' knee pair A0-S1,
// its map learnt from a wand recording of the same simulated rig (rig seed 1), to <= 3 degrees
// against the reference, where the same run without the map is far off.
TEST_F(ProcessJob, ACalibrationsPoseMapPosesItsPairAgainstTheReference) {
  SimulateOptions s;
  s.duration_s = 10.0;
  s.rig_phases = true;
  s.seed = 2;
  s.out_dir = dir_.file("mapped");
  const auto sim = run_simulate(s);
  const Rig rig = read_rig_file(sim.rig_path);
  const auto wand = test::run_pose_study("default", sim::Scenario::kWand, 30.0, 1, 1.0, {{0, 1}});
  CalibrationFile cal;
  cal.estimator = "precise";
  PairCalibrationRecord rec;
  rec.calibration.phase_rad = *rig_phases(rig, 0, 1);
  rec.calibration.pose_map = calibration::fit_pose_map(test::pose_training(wand.front())).map;
  cal.pairs["A0-S1"] = rec;
  const std::string cal_path = dir_.file("pose-map.json");
  write_calibration_file(cal_path, cal);
  const ReferenceTrack ref = read_reference_tsv(sim.reference_path);
  const int na = ref.node_index("A0"), ns = ref.node_index("S1");
  const auto median_angle = [&](const std::string& calibration_path, const std::string& name) {
    ProcessOptions o = estimator_options(sim, name, "precise");
    o.calibration_path = calibration_path;
    o.pose_out_path = dir_.file(name + "-pose.tsv");
    run_process(o);
    std::ifstream in(o.pose_out_path);
    std::string line;
    std::getline(in, line);
    std::vector<double> angles;
    const int p = 1;  // A0-S1
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::istringstream fields(line);
      for (std::string f; std::getline(fields, f, '\t');) v.push_back(f == "n/a" ? std::nan("") : std::stod(f));
      if (!std::isfinite(v[4 + 8 * p])) continue;
      const auto& ts = ref.time_s;
      const auto k = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), v[0]) - ts.begin());
      const std::size_t hi = std::min(k, ts.size() - 1), lo = hi == 0 ? 0 : hi - 1;
      const double u = hi == lo ? 0.0 : (v[0] - ts[lo]) / (ts[hi] - ts[lo]);
      const Eigen::Matrix3d ra = ref.orientations[na][lo].slerp(u, ref.orientations[na][hi]).toRotationMatrix();
      const Eigen::Matrix3d rs = ref.orientations[ns][lo].slerp(u, ref.orientations[ns][hi]).toRotationMatrix();
      const Eigen::Quaterniond q(v[4 + 8 * p], v[5 + 8 * p], v[6 + 8 * p], v[7 + 8 * p]);
      angles.push_back(Eigen::AngleAxisd(q.toRotationMatrix().transpose() * ra.transpose() * rs).angle() * 57.29577951308232);
    }
    EXPECT_GT(angles.size(), 800u) << name;  // 10 s at 93.75 frames per second, nearly all posed
    if (angles.empty()) return std::nan("");
    std::nth_element(angles.begin(), angles.begin() + static_cast<std::ptrdiff_t>(angles.size() / 2), angles.end());
    return angles[angles.size() / 2];
  };
  const double mapped = median_angle(cal_path, "mapped");
  const double plain = median_angle("", "plain");
  EXPECT_LE(mapped, 3.0);
  EXPECT_GT(plain, 1.5 * mapped);
}

// A paper training reads its recordings without the slope fit (it needs the
// plain sums only): such fields hold no precise ratios, and the precise
// estimator refuses them instead of smoothing ratios that were never fitted.
TEST_F(ProcessJob, FieldsReadWithoutTheSlopeFitRefuseThePreciseEstimator) {
  const std::string spec = dir_.file("rec/rig.json") + ":" + dir_.file("rec/raw.wav") + ":" +
                           dir_.file("rec/reference.tsv");
  RecordingFields both = load_recording(spec, "", {});
  RecordingFields plain = load_recording(spec, "", {}, {}, /*slope_fit=*/false);
  ASSERT_EQ(plain.pairs.size(), both.pairs.size());
  for (std::size_t p = 0; p < both.pairs.size(); ++p) {
    EXPECT_EQ(plain.pairs[p].ratio, both.pairs[p].ratio) << "the paper's ratios are the same";
    EXPECT_TRUE(plain.pairs[p].ratio_fit.empty());
    EXPECT_EQ(both.pairs[p].ratio_fit.size(), both.pairs[p].ratio.size());
  }
  EXPECT_THROW(apply_estimator(plain, "precise"), Error);
  apply_estimator(both, "precise");
  EXPECT_EQ(both.estimator, "precise");
}

// A calibration is trained and applied with one estimator (issue 13):
// calibrate --estimator precise trains on the smoothed ratios and records it;
// process then applies it with the precise estimator by default, and gives
// for every frame what calibrate's own evaluation computes from the same
// ratios (smooth_series, pair_distances: another path to the same numbers);
// on the validation recording it is closer to the truth than the paper's
// estimator calibrated the same way. The other estimator is refused, and so
// is live use of a precise calibration.
TEST_F(ProcessJob, APreciseCalibrationIsTrainedAndAppliedWithThePreciseEstimator) {
  SimulateOptions s;
  s.duration_s = 20.0;
  s.out_dir = dir_.file("train");
  const auto train = run_simulate(s);
  s.seed = 2;
  s.duration_s = 10.0;
  s.out_dir = dir_.file("val");
  const auto val = run_simulate(s);
  double mae[2] = {0, 0};
  std::optional<RecordingFields> val_fields;
  for (int k = 0; k < 2; ++k) {
    const std::string est = k == 0 ? "paper" : "precise";
    CalibrateOptions c;
    c.rig_path = train.rig_path;
    c.train = {train.audio_path + ":" + train.reference_path};
    c.train_options.method = "paper-gd";  // lm fits 20 s of gait too closely to generalize
    c.estimator = est;
    c.out_path = dir_.file("cal-" + est + ".json");
    const CalibrateReport cr = run_calibrate(c);
    EXPECT_EQ(cr.calibration.estimator, est);
    EXPECT_EQ(read_calibration_file(c.out_path).estimator, est);
    ProcessOptions o;
    o.rig_path = val.rig_path;
    o.audio_path = val.audio_path;
    o.calibration_path = c.out_path;  // no --estimator: the calibration's
    o.out_path = dir_.file("val-" + est + ".tsv");
    EXPECT_EQ(run_process(o).estimator, est);
    EvaluateOptions e;
    e.rig_path = val.rig_path;
    e.distances_path = o.out_path;
    e.reference_path = val.reference_path;
    mae[k] = run_evaluate(e).summary.mean_mae_m;
    if (k == 1) {
      // The same frames through calibrate's path, then the spectral stage
      // (its noise level from the unsmoothed slope fit's distances).
      RecordingFields f = read_recording(val.rig_path, val.audio_path, val.reference_path);
      const RecordingFields unsmoothed = f;
      apply_estimator(f, "precise");
      const DistanceTable d = read_distances_tsv(o.out_path);
      ASSERT_EQ(d.time_s.size(), f.pairs[0].time_s.size());
      const Rig rig = read_rig_file(val.rig_path);
      const auto spectral = estimator::offline_spectral(
          rig.sample_rate_hz / rig.frame_size, rig.matched_filter_length / rig.sample_rate_hz);
      for (std::size_t p = 0; p < f.pairs.size(); ++p) {
        // pair_distances of precise fields includes the spectral stage; the
        // same stage by hand, from the smoothed-only and the raw distances.
        const auto want = pair_distances(f.pairs[p], &cr.calibration);
        PairSeries smoothed_only = f.pairs[p], raw = unsmoothed.pairs[p];
        smoothed_only.ratio_unsmoothed.clear();
        raw.ratio = raw.ratio_fit;
        const auto by_hand =
            estimator::spectral_wiener(pair_distances(smoothed_only, &cr.calibration),
                                       pair_distances(raw, &cr.calibration), spectral);
        for (std::size_t n = 0; n < want.size(); ++n)
          if (std::isfinite(want[n])) {
            EXPECT_NEAR(by_hand[n], want[n], 1e-12) << p << " " << n;
            EXPECT_NEAR(d.distance_m[p][n], want[n], 6e-8) << p << " " << n;  // TSV: 0.1 um
          }
      }
      EXPECT_THROW(apply_estimator(f, "paper"), Error);  // the raw ratios are gone
      // The paper's estimator with a precise calibration: refused, named.
      o.estimator = "paper";
      o.out_path = dir_.file("mixed.tsv");
      const std::string msg = test::error_message([&] { run_process(o); });
      EXPECT_NE(msg.find("trained with --estimator precise"), std::string::npos) << msg;
      EXPECT_FALSE(fs::exists(o.out_path));
      // Live runs apply it with the (causal) precise estimator, and refuse
      // the paper's for it.
      Acquisition a;
      SourceOptions sim;
      sim.kind = SourceKind::kSimulated;
      sim.fast = true;
      a.open(sim, c.out_path);
      EXPECT_EQ(a.estimator(), estimator::Estimator::kPrecise);
      const std::string live =
          test::error_message([&] { a.set_estimator(estimator::Estimator::kPaper); });
      EXPECT_NE(live.find("trained with --estimator precise"), std::string::npos) << live;
      EXPECT_EQ(a.estimator(), estimator::Estimator::kPrecise);
    }
  }
  EXPECT_LT(mae[1], mae[0]) << "calibrated: paper " << mae[0] << " m, precise " << mae[1] << " m";
}

}  // namespace
}  // namespace metrack::io
