// A full disk ends the recording with a readable file: first through the
// writer's own free-space check (a clean close, end_reason "disk full: ..."),
// then through a real ENOSPC with the check off. A small tmpfs is mounted for
// each test, so this needs root.
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_writer.h"
#include "tests/io/session_h5/session_test_data.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using namespace metrack::test::session;
using test::TempDir;

// Sized so that the raw stream (16 channels x 48 kHz of incompressible floats,
// 3 MB/s) fills it within a few hundred frames.
constexpr const char* kFsSize = "size=6m";
constexpr std::uint64_t kMinFree = 1'500'000;
constexpr std::int64_t kMaxFrames = 2000;  // > 6 MB of raw samples: the loop must end first

class SessionDiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs";
    mount_point_ = dir_.path() / "small";
    std::filesystem::create_directories(mount_point_);
    if (::mount("tmpfs", mount_point_.c_str(), "tmpfs", 0, kFsSize) != 0) {
      FAIL() << "mount -t tmpfs -o " << kFsSize << " failed: " << std::strerror(errno);
    }
    mounted_ = true;
  }
  void TearDown() override {
    // MNT_DETACH: even if something still held a file open, the test leaves no mount.
    if (mounted_ && ::umount2(mount_point_.c_str(), MNT_DETACH) != 0) {
      ADD_FAILURE() << "umount " << mount_point_ << ": " << std::strerror(errno);
    }
  }
  std::string file(const char* name) const { return (mount_point_ / name).string(); }

  // One frame of raw samples and results, then maybe_flush. Returns its result.
  static bool record_frame(SessionWriter& w, const SessionLayout& layout, std::int64_t i) {
    const auto raw = raw_block(i * 512, 512, 16);
    w.append_raw(raw.data(), 512);
    w.append_frame(make_frame(layout, i).record());
    if (i % 100 == 0) w.add_event(make_frame(layout, i).time_s, event_label(i / 100));
    return w.maybe_flush();
  }

  TempDir dir_;
  std::filesystem::path mount_point_;
  bool mounted_ = false;
};

// Frames and raw samples of a reader match the generator, row for row.
void expect_rows_intact(const SessionReader& r) {
  const SessionData d = r.read_all();
  for (std::int64_t i = 0; i < d.frame_count(); ++i) {
    const TestFrame f = make_frame(r.layout(), i);
    ASSERT_EQ(d.end_sample[i], f.end_sample) << "frame " << i;
    ASSERT_TRUE(same_bits(d.distance_m[1][i], f.distance[1])) << "frame " << i;
    ASSERT_TRUE(same_bits(d.field_matrix[4][9 * i + 3], f.field[9 * 4 + 3])) << "frame " << i;
  }
  const std::int64_t n = r.raw_frame_count();
  std::vector<float> raw(static_cast<std::size_t>(n) * 16);
  ASSERT_EQ(r.read_raw(0, n, raw.data()), n);
  EXPECT_TRUE(raw == raw_block(0, n, 16));
}

// After a write error: every row flushed before it is in the file, intact,
// and nothing the writer never took.
void expect_flushed_rows_kept(const SessionReader& r, std::int64_t flushed,
                              std::int64_t flushed_raw, const SessionWriter& w) {
  EXPECT_GE(r.frame_count(), flushed);
  EXPECT_GE(r.raw_frame_count(), flushed_raw);
  EXPECT_LE(r.frame_count(), w.frames_written());
  expect_rows_intact(r);
}

TEST_F(SessionDiskFull, FreeSpaceCheckEndsTheRecordingCleanly) {
  const std::string path = file("full.h5");
  const SessionLayout layout = test_layout();
  SessionWriter::Options options;
  options.min_free_bytes = kMinFree;
  SessionWriter w(path, layout, test_metadata(), options);
  std::int64_t i = 0;
  while (i < kMaxFrames && record_frame(w, layout, i)) ++i;
  ASSERT_LT(i, kMaxFrames) << "maybe_flush never reported the full disk";
  EXPECT_FALSE(w.is_open());
  EXPECT_EQ(w.close_error(), "");
  EXPECT_EQ(w.end_reason().rfind("disk full: ", 0), 0u) << w.end_reason();

  const SessionReader r(path);
  EXPECT_TRUE(r.closed_cleanly());
  EXPECT_FALSE(r.recovered());
  EXPECT_EQ(r.end_reason(), w.end_reason());
  // Everything appended is in the file, up to the frame that hit the limit.
  EXPECT_EQ(r.frame_count(), w.frames_written());
  EXPECT_EQ(r.frame_count(), i + 1);
  EXPECT_EQ(r.raw_frame_count(), w.raw_frames_written());
  EXPECT_EQ(r.event_count(), w.events_written());
  expect_rows_intact(r);
  std::printf("[ info     ] free-space stop after %lld frames, file %.2f MB: %s\n",
              static_cast<long long>(r.frame_count()),
              static_cast<double>(std::filesystem::file_size(path)) / 1e6, r.end_reason().c_str());
}

// With the check off, HDF5 itself hits ENOSPC. Observed with HDF5 1.10.8:
// the flush that hits it throws ("errno = 28 ... No space left on device"),
// close() reports the failure but, after shrinking every dataset back to the
// last complete flush, still closes the file with its end_reason. Without
// that shrink the closed file claimed the unwritten raw rows, which read back
// as zeros. Either way (closed, or left open and recovered) the reader must
// see every row flushed before the error, intact.
TEST_F(SessionDiskFull, RealEnospcStillLeavesAReadableFile) {
  const std::string path = file("enospc.h5");
  const SessionLayout layout = test_layout();
  SessionWriter::Options options;
  options.min_free_bytes = 0;
  // Flush every frame: what was flushed before the error is then known exactly.
  options.flush_interval = std::chrono::milliseconds(0);
  SessionWriter w(path, layout, test_metadata(), options);
  std::string error;
  std::int64_t flushed = 0, flushed_raw = 0;
  for (std::int64_t i = 0; i < kMaxFrames && error.empty(); ++i) {
    try {
      ASSERT_TRUE(record_frame(w, layout, i));
      flushed = w.frames_flushed();
      flushed_raw = w.raw_frames_flushed();
    } catch (const Error& e) {
      error = e.what();
    }
  }
  ASSERT_FALSE(error.empty()) << "6 MB of raw samples fit on a 6 MB file system?";
  EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
  EXPECT_NE(error.find("No space left on device"), std::string::npos) << error;
  // After the error the writer accepts nothing but close().
  EXPECT_THROW(w.append_frame(make_frame(layout, 0).record()), Error);
  const bool clean = w.close("write error: " + error);
  EXPECT_FALSE(clean);
  EXPECT_NE(w.close_error(), "");

  const SessionReader r(path);
  expect_flushed_rows_kept(r, flushed, flushed_raw, w);
  std::printf(
      "[ info     ] ENOSPC after %lld frames (%lld flushed): reader: %lld frames, "
      "recovered=%d, closed_cleanly=%d, end_reason \"%.40s\"\n[ info     ] close: %.300s\n",
      static_cast<long long>(w.frames_written()), static_cast<long long>(flushed),
      static_cast<long long>(r.frame_count()), r.recovered(), r.closed_cleanly(),
      r.end_reason().c_str(), w.close_error().c_str());
}

// Worse: ENOSPC, then another program takes every block left before close().
// Observed with HDF5 1.10.8: closing still succeeds, since the final metadata
// goes to blocks the file already has; were it to fail, the file would keep
// its "open for writing" flag and the reader would recover it (as after
// kill -9). Either way the flushed rows must be there, intact.
TEST_F(SessionDiskFull, NoRoomEvenToCloseStillLeavesTheFlushedRows) {
  const std::string path = file("noroom.h5");
  const SessionLayout layout = test_layout();
  SessionWriter::Options options;
  options.min_free_bytes = 0;
  options.flush_interval = std::chrono::milliseconds(0);
  SessionWriter w(path, layout, test_metadata(), options);
  std::int64_t flushed = 0, flushed_raw = 0;
  bool failed = false;
  for (std::int64_t i = 0; i < kMaxFrames && !failed; ++i) {
    try {
      ASSERT_TRUE(record_frame(w, layout, i));
      flushed = w.frames_flushed();
      flushed_raw = w.raw_frames_flushed();
    } catch (const Error&) {
      failed = true;
    }
  }
  ASSERT_TRUE(failed);
  {
    // Fill every remaining block.
    const std::string filler = file("filler.bin");
    FILE* f = std::fopen(filler.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    const std::vector<char> block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
    }
    std::fclose(f);
  }
  EXPECT_FALSE(w.close("write error"));
  EXPECT_NE(w.close_error(), "");

  const SessionReader r(path);
  expect_flushed_rows_kept(r, flushed, flushed_raw, w);
  std::printf(
      "[ info     ] no room to close: %lld frames flushed; reader: %lld frames, "
      "recovered=%d, closed_cleanly=%d, end_reason \"%s\"\n[ info     ] close: %.400s\n",
      static_cast<long long>(flushed), static_cast<long long>(r.frame_count()), r.recovered(),
      r.closed_cleanly(), r.end_reason().c_str(), w.close_error().c_str());
}

}  // namespace
}  // namespace metrack::io
