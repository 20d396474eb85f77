// Crash safety (DESIGN 5: a crash loses at most the last second) and flush
// cadence, with real processes: a writer SIGKILLed at a random moment, and an
// SWMR reader in another process while the writer is still recording.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_writer.h"
#include "tests/io/session_h5/session_test_data.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using namespace metrack::test::session;
using test::TempDir;
using Clock = std::chrono::steady_clock;

// DESIGN 5: what survives a crash is everything up to at most one second
// before it.
constexpr std::int64_t kMaxLossNs = 1'000'000'000;
constexpr double kFramePeriodS = 512.0 / 48000.0;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

// One progress line of the helper: "appended|flushed <frames> <raw> <steady ns>".
struct Progress {
  std::string what;
  std::int64_t frames = 0, raw = 0, t_ns = 0;
};

// The helper writer as a child process with its stdout on a pipe.
class ChildWriter {
 public:
  ChildWriter(const std::string& path, double seconds) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], STDOUT_FILENO);
      ::close(fds[0]);
      ::close(fds[1]);
      const std::string secs = std::to_string(seconds);
      ::execl(METRACK_SESSION_HELPER, METRACK_SESSION_HELPER, "write", path.c_str(), secs.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
  }
  ~ChildWriter() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (fd_ >= 0) ::close(fd_);
  }

  // Reads progress lines until `until` (or end of output).
  void read_until(Clock::time_point until) {
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
      if (left.count() <= 0) return;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return;
      if (!read_some()) return;
    }
  }
  bool wait_for_first_line(std::chrono::seconds timeout) {
    const auto until = Clock::now() + timeout;
    while (lines_.empty() && Clock::now() < until) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 100) < 0 || ((p.revents & POLLIN) != 0 && !read_some())) return false;
    }
    return !lines_.empty();
  }
  // Kills the child and collects every line it wrote before dying.
  std::int64_t kill_now() {
    const std::int64_t t = now_ns();
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    killed_by_signal_ = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    pid_ = -1;
    while (read_some()) {
    }
    return t;
  }
  bool killed_by_signal() const { return killed_by_signal_; }
  const std::vector<Progress>& lines() const { return lines_; }

 private:
  bool read_some() {
    char buf[4096];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n <= 0) return false;
    pending_.append(buf, static_cast<std::size_t>(n));
    std::size_t nl;
    while ((nl = pending_.find('\n')) != std::string::npos) {
      std::istringstream line(pending_.substr(0, nl));
      pending_.erase(0, nl + 1);
      Progress p;
      if (line >> p.what >> p.frames >> p.raw >> p.t_ns) lines_.push_back(p);
    }
    return true;
  }

  pid_t pid_ = -1;
  int fd_ = -1;
  std::string pending_;
  std::vector<Progress> lines_;
  bool killed_by_signal_ = false;
};

// Checks that every frame and raw sample the reader holds equals what the
// writer wrote.
void expect_intact(const SessionReader& r) {
  const SessionLayout& layout = r.layout();
  const SessionData d = r.read_all();
  for (std::int64_t i = 0; i < d.frame_count(); ++i) {
    const TestFrame f = make_frame(layout, i);
    ASSERT_EQ(d.end_sample[i], f.end_sample) << "frame " << i;
    for (int p = 0; p < layout.pairs(); ++p) {
      ASSERT_TRUE(same_bits(d.distance_m[p][i], f.distance[p])) << "frame " << i;
      ASSERT_TRUE(same_bits(d.field_matrix[p][9 * i + 8], f.field[9 * p + 8])) << "frame " << i;
    }
    ASSERT_EQ(d.coil_current_a[5][i], f.current[5]) << "frame " << i;
  }
  const std::int64_t n = r.raw_frame_count();
  std::vector<float> raw(static_cast<std::size_t>(n * layout.input_channels));
  ASSERT_EQ(r.read_raw(0, n, raw.data()), n);
  EXPECT_TRUE(raw == raw_block(0, n, layout.input_channels));
  for (const SessionEvent& e : d.events) EXPECT_EQ(e.label.rfind("event ", 0), 0u);
}

// ---------------------------------------------------------------------------
// kill -9
// ---------------------------------------------------------------------------

TEST(SessionCrash, KillNineLosesAtMostTheLastSecond) {
  TempDir dir;
  const std::string path = dir.file("killed.h5");
  std::random_device rd;
  const unsigned seed = rd();
  SCOPED_TRACE("seed " + std::to_string(seed));
  // Kill between 1.1 s (so the one-second promise is not vacuous) and 2.7 s
  // of a 3 s recording.
  std::mt19937 rng(seed);
  const double kill_after_s = std::uniform_real_distribution<double>(1.1, 2.7)(rng);

  ChildWriter child(path, 3.0);
  // Wait for the first frame, then time the kill from there.
  ASSERT_TRUE(child.wait_for_first_line(std::chrono::seconds(5)));
  ASSERT_FALSE(child.lines().empty()) << "the writer process reported nothing";
  const auto start = Clock::now();
  child.read_until(start + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(kill_after_s)));
  const std::int64_t kill_ns = child.kill_now();
  ASSERT_TRUE(child.killed_by_signal()) << "the writer ended before the kill";

  std::int64_t appended = 0, appended_raw = 0, flushed = 0, flushed_raw = 0;
  std::int64_t due = 0, due_raw = 0;  // appended at least a second before the kill
  for (const Progress& p : child.lines()) {
    if (p.what == "appended") {
      appended = p.frames;
      appended_raw = p.raw;
      if (p.t_ns <= kill_ns - kMaxLossNs) {
        due = p.frames;
        due_raw = p.raw;
      }
    } else if (p.what == "flushed") {
      flushed = p.frames;
      flushed_raw = p.raw;
    }
  }
  ASSERT_GT(due, 0);
  ASSERT_GT(flushed, 0);

  const SessionReader r(path);
  EXPECT_TRUE(r.recovered());
  EXPECT_FALSE(r.closed_cleanly());
  EXPECT_EQ(r.end_reason(), "");
  // Everything flushed, and everything older than a second, is there; nothing
  // that was never appended (one frame may be appended but not yet reported).
  EXPECT_GE(r.frame_count(), flushed);
  EXPECT_GE(r.frame_count(), due);
  EXPECT_LE(r.frame_count(), appended + 1);
  EXPECT_GE(r.raw_frame_count(), flushed_raw);
  EXPECT_GE(r.raw_frame_count(), due_raw);
  EXPECT_LE(r.raw_frame_count(), appended_raw + 512);
  EXPECT_GE(r.event_count(), (due - 1) / 50 + 1);
  const double lost_s = static_cast<double>(appended - r.frame_count()) * kFramePeriodS;
  std::printf(
      "[ info     ] killed after %.2f s: %lld frames appended, %lld flushed, %lld "
      "recovered (%.2f s lost), %lld raw instants\n",
      kill_after_s, static_cast<long long>(appended), static_cast<long long>(flushed),
      static_cast<long long>(r.frame_count()), lost_s, static_cast<long long>(r.raw_frame_count()));
  expect_intact(r);

  // What the platform notes say about other readers: h5clear -s makes the
  // file readable by anything (h5dump has no SWMR mode). On a copy: the
  // original stays as the writer left it.
  const std::string h5clear = METRACK_H5CLEAR, h5dump = METRACK_H5DUMP;
  if (h5clear.find("NOTFOUND") == std::string::npos &&
      h5dump.find("NOTFOUND") == std::string::npos) {
    const std::string copy = dir.file("cleared.h5");
    std::filesystem::copy_file(path, copy);
    const std::string quiet = " > /dev/null 2>&1";
    EXPECT_NE(std::system((h5dump + " -H '" + copy + "'" + quiet).c_str()), 0);
    EXPECT_EQ(std::system((h5clear + " -s '" + copy + "'" + quiet).c_str()), 0);
    EXPECT_EQ(std::system((h5dump + " -H '" + copy + "'" + quiet).c_str()), 0);
    const SessionReader cleared(copy);
    EXPECT_FALSE(cleared.recovered());
    EXPECT_FALSE(cleared.closed_cleanly());  // no end_reason: still not a clean close
    EXPECT_EQ(cleared.frame_count(), r.frame_count());
  }
}

// ---------------------------------------------------------------------------
// Flush cadence: an SWMR reader in another process sees the rows while the
// writer is still recording, within a second.
// ---------------------------------------------------------------------------

struct ProbeResult {
  long long frames = -1, raw = -1, events = -1;
  int recovered = -1, clean = -1, intact = -1;
  std::string text;
};

ProbeResult probe(const std::string& path) {
  ProbeResult r;
  const std::string command = std::string(METRACK_SESSION_HELPER) + " probe '" + path + "'";
  FILE* p = ::popen(command.c_str(), "r");
  if (p == nullptr) return r;
  char buf[1024] = {0};
  if (std::fgets(buf, sizeof buf, p) != nullptr) r.text = buf;
  ::pclose(p);
  std::sscanf(buf, "frames=%lld raw=%lld events=%lld recovered=%d clean=%d intact=%d", &r.frames,
              &r.raw, &r.events, &r.recovered, &r.clean, &r.intact);
  return r;
}

TEST(SessionFlushCadence, ConcurrentReaderSeesRowsWithinASecond) {
  TempDir dir;
  const std::string path = dir.file("live.h5");
  const SessionLayout layout = test_layout();
  SessionWriter w(path, layout, test_metadata());
  // (time, frames appended) after each frame, at real pace, maybe_flush only.
  std::vector<std::pair<Clock::time_point, std::int64_t>> history;
  const auto start = Clock::now();
  const auto period = std::chrono::duration<double>(kFramePeriodS);
  const auto record_for = [&](double seconds) {
    while (Clock::now() - start < std::chrono::duration<double>(seconds)) {
      const std::int64_t i = w.frames_written();
      std::this_thread::sleep_until(
          start + std::chrono::duration_cast<Clock::duration>(period * static_cast<double>(i)));
      const auto raw = raw_block(i * 512, 512, 16);
      w.append_raw(raw.data(), 512);
      w.append_frame(make_frame(layout, i).record());
      ASSERT_TRUE(w.maybe_flush());
      history.emplace_back(Clock::now(), w.frames_written());
    }
  };
  const auto due_at = [&](Clock::time_point t) {
    std::int64_t due = 0;
    for (const auto& [when, frames] : history) {
      if (when <= t - std::chrono::nanoseconds(kMaxLossNs)) due = frames;
    }
    return due;
  };

  record_for(1.3);
  const auto probe_time = Clock::now();
  const ProbeResult first = probe(path);
  ASSERT_GE(first.frames, 0) << first.text;
  EXPECT_EQ(first.recovered, 1) << first.text;  // open for writing: SWMR read
  EXPECT_EQ(first.clean, 0) << first.text;
  EXPECT_EQ(first.intact, 1) << first.text;
  EXPECT_GE(first.frames, due_at(probe_time)) << first.text;
  EXPECT_GT(first.frames, 0) << first.text;
  EXPECT_LE(first.frames, w.frames_written()) << first.text;
  EXPECT_GE(first.raw, due_at(probe_time) * 512) << first.text;

  // Still recording: a later reader sees more.
  record_for(2.0);
  const auto probe_time2 = Clock::now();
  const ProbeResult second = probe(path);
  EXPECT_GE(second.frames, due_at(probe_time2)) << second.text;
  EXPECT_GT(second.frames, first.frames) << second.text;
  EXPECT_EQ(second.intact, 1) << second.text;

  ASSERT_TRUE(w.close("user stop"));
  const ProbeResult after = probe(path);
  EXPECT_EQ(after.frames, w.frames_written()) << after.text;
  EXPECT_EQ(after.recovered, 0) << after.text;
  EXPECT_EQ(after.clean, 1) << after.text;
}

}  // namespace
}  // namespace metrack::io
