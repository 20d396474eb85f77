// A separate process for the session_h5 tests: a writer that the kill test
// SIGKILLs mid-recording, and a reader that opens a session another process
// is still writing (SWMR readers must be separate processes: HDF5 shares one
// open file per process).
//
//   session_test_helper write <path> <seconds>
//     records at real pace (a frame of 512 samples every 10.67 ms, raw too, an
//     event every 50 frames) and reports on stdout, one line each:
//       appended <frames> <raw frames> <steady ns>   after each frame
//       flushed <frames> <raw frames> <steady ns>    after each completed flush
//       closed                                       at the end
//   session_test_helper probe <path>
//     prints "frames=F raw=R events=E recovered=0|1 clean=0|1 intact=0|1"
//     (intact: every row equals the generator's), or "error=<message>".
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_writer.h"
#include "tests/io/session_h5/session_test_data.h"

namespace {

using namespace metrack;
using namespace metrack::test::session;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// write(2), not stdio: a line must be in the pipe the moment it is reported,
// with nothing left in a user-space buffer when SIGKILL arrives.
void report(const char* what, std::int64_t a, std::int64_t b) {
  char line[128];
  const int n =
      std::snprintf(line, sizeof line, "%s %lld %lld %lld\n", what, static_cast<long long>(a),
                    static_cast<long long>(b), static_cast<long long>(steady_ns()));
  (void)!::write(STDOUT_FILENO, line, static_cast<std::size_t>(n));
}

int write_session(const std::string& path, double seconds) {
  const io::SessionLayout layout = test_layout();
  io::SessionWriter writer(path, layout, test_metadata());
  const auto period = std::chrono::duration<double>(layout.frame_size / layout.sample_rate_hz);
  const auto start = std::chrono::steady_clock::now();
  std::int64_t flushed = 0;
  for (std::int64_t i = 0;; ++i) {
    const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      period * static_cast<double>(i));
    if (std::chrono::duration<double>(deadline - start).count() >= seconds) break;
    std::this_thread::sleep_until(deadline);
    const auto raw = raw_block(i * layout.frame_size, layout.frame_size, layout.input_channels);
    writer.append_raw(raw.data(), layout.frame_size);
    writer.append_frame(make_frame(layout, i).record());
    if (i % 50 == 0) writer.add_event(make_frame(layout, i).time_s, event_label(i / 50));
    report("appended", writer.frames_written(), writer.raw_frames_written());
    writer.maybe_flush();
    if (writer.frames_flushed() != flushed) {
      flushed = writer.frames_flushed();
      report("flushed", writer.frames_flushed(), writer.raw_frames_flushed());
    }
  }
  writer.close("user stop");
  (void)!::write(STDOUT_FILENO, "closed\n", 7);
  return 0;
}

bool intact(const io::SessionReader& reader) {
  const io::SessionLayout& layout = reader.layout();
  const io::SessionData d = reader.read_all();
  for (std::int64_t i = 0; i < d.frame_count(); ++i) {
    const TestFrame f = make_frame(layout, i);
    if (d.end_sample[i] != f.end_sample || !same_bits(d.time_s[i], f.time_s)) return false;
    for (int p = 0; p < layout.pairs(); ++p) {
      if (!same_bits(d.distance_m[p][i], f.distance[p])) return false;
      if (!same_bits(d.reference_distance_m[p][i], f.reference[p])) return false;
    }
  }
  const std::int64_t n = reader.raw_frame_count();
  std::vector<float> raw(static_cast<std::size_t>(n * layout.input_channels));
  if (reader.read_raw(0, n, raw.data()) != n) return false;
  return raw == raw_block(0, n, layout.input_channels);
}

int probe(const std::string& path) {
  try {
    const io::SessionReader reader(path);
    std::printf("frames=%lld raw=%lld events=%lld recovered=%d clean=%d intact=%d\n",
                static_cast<long long>(reader.frame_count()),
                static_cast<long long>(reader.raw_frame_count()),
                static_cast<long long>(reader.event_count()), reader.recovered() ? 1 : 0,
                reader.closed_cleanly() ? 1 : 0, intact(reader) ? 1 : 0);
  } catch (const std::exception& e) {
    std::printf("error=%s\n", e.what());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 4 && std::strcmp(argv[1], "write") == 0) {
      return write_session(argv[2], std::stod(argv[3]));
    }
    if (argc == 3 && std::strcmp(argv[1], "probe") == 0) return probe(argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "session_test_helper: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "usage: session_test_helper write <path> <seconds> | probe <path>\n");
  return 2;
}
