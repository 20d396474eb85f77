// Two metrack commands at once on one file, as two terminals (or a script's
// `&`) run them: concurrent `annotate` appends all arrive; of two `record`
// runs into one name one records and the other says it wrote nothing. And a
// sidecar that is no regular file is refused at once by name.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/review/annotations.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using metrack::test::CommandResult;
using metrack::test::run;
using metrack::test::TempDir;

bool has(const CommandResult& r, const std::string& text) {
  return r.output.find(text) != std::string::npos;
}

// `count` command lines started at once; their results in order.
std::vector<CommandResult> run_at_once(const std::vector<std::string>& commands) {
  std::vector<std::future<CommandResult>> running;
  for (const auto& c : commands)
    running.push_back(std::async(std::launch::async, [c] { return run(c); }));
  std::vector<CommandResult> out;
  for (auto& f : running) out.push_back(f.get());
  return out;
}

TEST(ConcurrentCli, AnnotateAppendsAtTheSameTimeAllArrive) {
  TempDir dir;
  const std::string s = dir.file("s.h5");
  ASSERT_EQ(run("record --device sim --fast --duration 1 --out " + s).exit_code, 0);
  constexpr int kRounds = 10, kWriters = 4;
  for (int round = 0; round < kRounds; ++round) {
    std::vector<std::string> commands;
    for (int w = 0; w < kWriters; ++w)
      commands.push_back("annotate --session " + s + " --at 0.5 --text 'round " +
                         std::to_string(round) + " writer " + std::to_string(w) + "'");
    for (const auto& r : run_at_once(commands)) ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const metrack::io::SessionReader reader(s);
  const auto notes = metrack::io::read_annotations(s, reader.created_utc());
  EXPECT_EQ(notes.size(), static_cast<std::size_t>(kRounds * kWriters));
  const auto list = run("annotate --session " + s);
  EXPECT_TRUE(has(list, std::to_string(kRounds * kWriters) + " annotations")) << list.output;
}

TEST(ConcurrentCli, ASidecarLinkedToDevZeroIsRefusedAtOnce) {
  TempDir dir;
  const std::string s = dir.file("s.h5");
  ASSERT_EQ(run("record --device sim --fast --duration 1 --out " + s).exit_code, 0);
  const std::string sidecar = metrack::io::annotations_path(s);
  fs::create_symlink("/dev/zero", sidecar);
  for (const std::string& cmd :
       {"annotate --session " + s, "annotate --session " + s + " --at 0.5 --text x"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run(cmd);
    const double took_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_TRUE(has(r, sidecar + ": annotations: not a regular file")) << r.output;
    EXPECT_LT(took_s, 5.0);
  }
  EXPECT_TRUE(fs::is_symlink(sidecar));
}

// Two recorders started into one name: the first to create the file records
// it; the other is refused either when it checks the name or, if the file
// appeared after that check, when it would create it. Either way it says
// the file exists and that it wrote nothing, and never reports the other's
// file as its own ("wrote s.h5: 0 frames", "not closed cleanly").
TEST(ConcurrentCli, OfTwoRecordsIntoOneNameTheSecondSaysItWroteNothing) {
  TempDir dir;
  for (int round = 0; round < 6; ++round) {
    const std::string s = dir.file("s" + std::to_string(round) + ".h5");
    const std::string cmd = "record --device sim --duration 1 --out " + s;
    const auto results = run_at_once({cmd, cmd});
    int recorded = 0;
    for (const auto& r : results) {
      if (r.exit_code == 0) {
        ++recorded;
        EXPECT_TRUE(has(r, "wrote " + s)) << r.output;
        continue;
      }
      EXPECT_TRUE(has(r, "exists")) << r.output;
      EXPECT_FALSE(has(r, "wrote " + s)) << r.output;
      EXPECT_FALSE(has(r, "not closed cleanly")) << r.output;
    }
    EXPECT_EQ(recorded, 1) << results[0].output << "\n" << results[1].output;
    const metrack::io::SessionReader reader(s);
    EXPECT_TRUE(reader.closed_cleanly());
    EXPECT_GT(reader.frame_count(), 80);
  }
}

}  // namespace
