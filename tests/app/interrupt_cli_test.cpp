// SIGINT (Ctrl-C), SIGTERM (kill, timeout, systemd) and SIGHUP (the terminal
// closed) all stop a command the same way (io/interrupt_signals.h): an output
// being written leaves no ".NAME.partial-PID-N" file and no half output, and
// a recording in progress closes its session with every frame recorded.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "io/session_h5/session_reader.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using metrack::test::run;
using metrack::test::TempDir;
using Clock = std::chrono::steady_clock;

struct Child {
  pid_t pid = -1;
  std::string log;
};

// Starts `metrack ARGS` with stdout and stderr into `log`.
Child start(const std::string& args, const std::string& log) {
  const std::string cmd = "exec " + std::string(METRACK_CLI) + " " + args + " > " + log + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return {pid, log};
}

// Whether process `pid` catches `signo` (its SigCgt mask in /proc).
bool catches(pid_t pid, int signo) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("SigCgt:", 0) == 0)
      return (std::stoull(line.substr(7), nullptr, 16) >> (signo - 1)) & 1;
  return false;
}

std::vector<std::string> partial_files(const std::string& folder) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.path().filename().string().find(".partial-") != std::string::npos)
      out.push_back(e.path().filename().string());
  return out;
}

// Waits (up to 20 s) until a temporary output file exists in `folder`: the
// command is then in the middle of writing.
bool wait_for_partial(const std::string& folder) {
  const auto until = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < until) {
    if (!partial_files(folder).empty()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

struct Ended {
  bool exited = false;
  int code = -1;
  int signal = 0;
  std::string output;
};

Ended finish(const Child& c) {
  int status = 0;
  waitpid(c.pid, &status, 0);
  std::ifstream log(c.log);
  Ended e;
  e.output.assign(std::istreambuf_iterator<char>(log), {});
  e.exited = WIFEXITED(status);
  e.code = e.exited ? WEXITSTATUS(status) : -1;
  e.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  return e;
}

std::string signal_name(int signo) {
  return signo == SIGTERM ? "SIGTERM" : signo == SIGHUP ? "SIGHUP" : "SIGINT";
}

class InterruptCli : public ::testing::TestWithParam<int> {
 protected:
  // Runs `args` (writing into dir_), sends the signal while a temporary
  // output file exists, and checks the run ended as an interrupt that left
  // no temporary file.
  Ended interrupt_mid_write(const std::string& args) {
    const Child c = start(args, dir_.file("run.log"));
    for (int k = 0; k < 500 && !catches(c.pid, GetParam()); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const bool writing = wait_for_partial(out_dir());
    kill(c.pid, GetParam());
    const Ended e = finish(c);
    EXPECT_TRUE(writing) << "the command wrote no temporary file: " << e.output;
    EXPECT_TRUE(e.exited) << signal_name(GetParam()) << " killed the process: " << e.output;
    EXPECT_EQ(e.code, 130) << e.output;
    EXPECT_NE(e.output.find("interrupted"), std::string::npos) << e.output;
    EXPECT_EQ(partial_files(out_dir()), std::vector<std::string>{}) << e.output;
    return e;
  }
  std::string out_dir() const { return dir_.file("out"); }
  TempDir dir_;
};

TEST_P(InterruptCli, SimulateLeavesNoPartialFile) {
  fs::create_directories(out_dir());
  interrupt_mid_write("simulate --scenario gait --duration 120 --out " + out_dir());
  // Nothing half-written under a final name either.
  EXPECT_FALSE(fs::exists(out_dir() + "/raw.wav"));
  EXPECT_FALSE(fs::exists(out_dir() + "/reference.tsv"));
}

TEST_P(InterruptCli, ProcessLeavesNoPartialFileAndNoOutput) {
  const std::string in = dir_.file("in");
  const auto s = run("simulate --scenario gait --duration 40 --out " + in);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  fs::create_directories(out_dir());
  interrupt_mid_write("process --rig " + in + "/rig.json --audio " + in + "/raw.wav --out " +
                      out_dir() + "/d.tsv");
  EXPECT_FALSE(fs::exists(out_dir() + "/d.tsv"));
}

TEST_P(InterruptCli, RecordClosesItsSessionWithEveryFrame) {
  // The simulated rig runs in real time: the signal comes 2 s in.
  const std::string out = dir_.file("rec.h5");
  const Child c = start("record --device sim --duration 60 --out " + out, dir_.file("run.log"));
  const auto until = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < until && !(catches(c.pid, GetParam()) && fs::exists(out)))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  kill(c.pid, GetParam());
  const Ended e = finish(c);
  ASSERT_TRUE(e.exited) << signal_name(GetParam()) << " killed the recorder: " << e.output;
  EXPECT_EQ(e.code, 130) << e.output;
  const metrack::io::SessionReader reader(out);
  EXPECT_TRUE(reader.closed_cleanly()) << e.output;
  EXPECT_FALSE(reader.recovered());
  EXPECT_FALSE(reader.end_reason().empty());
  // About 2 s of frames (93.75 per second), all of them in the file.
  EXPECT_GT(reader.frame_count(), 90);
  EXPECT_LT(reader.frame_count(), 60 * 93);
  EXPECT_NE(e.output.find(std::to_string(reader.frame_count()) + " frames"), std::string::npos)
      << e.output;
}

INSTANTIATE_TEST_SUITE_P(Signals, InterruptCli, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return signal_name(info.param);
                         });

}  // namespace
