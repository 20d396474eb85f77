// The process job's promises about files (issue 9): an interrupted run writes
// nothing and leaves an earlier output as it was; outputs are refused before
// any work; the distances do not depend on --phases.
#include "io/jobs/process.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stop_token>

#include <gtest/gtest.h>

#include "io/jobs/simulate.h"
#include "tests/support/files.h"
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

}  // namespace
}  // namespace metrack::io
