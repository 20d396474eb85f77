// Files that are not (intact) metrack sessions: each gives a metrack::Error
// that names the file and says what is wrong.
#include <hdf5.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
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

// Everything a reader of a damaged file may do; the first failure's message.
std::string open_and_read_everything(const std::string& path) {
  return test::error_message([&] {
    const SessionReader r(path);
    (void)r.read_all();
    std::vector<float> raw(static_cast<std::size_t>(r.raw_frame_count()) * 16);
    r.read_raw(0, r.raw_frame_count(), raw.data());
  });
}

void write_closed_session(const std::string& path, std::int64_t frames) {
  const SessionLayout layout = test_layout();
  SessionWriter w(path, layout, test_metadata());
  for (std::int64_t i = 0; i < frames; ++i) {
    const auto raw = raw_block(i * 512, 512, 16);
    w.append_raw(raw.data(), 512);
    w.append_frame(make_frame(layout, i).record());
  }
  ASSERT_TRUE(w.close("user stop"));
}

// A foreign HDF5 file: a dataset of random numbers and, optionally, a root
// "format" attribute.
void write_foreign(const std::string& path, const char* format) {
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  std::mt19937 rng(7);
  std::vector<double> v(1000);
  for (double& x : v) x = std::uniform_real_distribution<double>(-1, 1)(rng);
  const hsize_t n = v.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t ds =
      H5Dcreate2(f, "random", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  if (format != nullptr) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, std::strlen(format) + 1);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(f, "format", type, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attr, type, format);
    H5Aclose(attr);
    H5Sclose(scalar);
    H5Tclose(type);
  }
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(f);
}

void expect_message(const std::string& msg, const std::string& path, const std::string& what) {
  EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find(what), std::string::npos) << msg;
}

TEST(SessionDamage, TruncatedClosedFile) {
  TempDir dir;
  const std::string path = dir.file("cut.h5");
  write_closed_session(path, 200);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  expect_message(open_and_read_everything(path), path, "truncated or damaged");
}

TEST(SessionDamage, TruncatedFileLeftOpenByItsWriter) {
  TempDir dir;
  const std::string path = dir.file("live.h5");
  const std::string copy = dir.file("copy.h5");
  const SessionLayout layout = test_layout();
  SessionWriter w(path, layout, test_metadata());
  for (std::int64_t i = 0; i < 200; ++i) {
    const auto raw = raw_block(i * 512, 512, 16);
    w.append_raw(raw.data(), 512);
    w.append_frame(make_frame(layout, i).record());
  }
  w.flush();
  // A copy of a file still open for writing carries the status flag: the
  // reader takes the SWMR path, which skips HDF5's end-of-file check.
  std::filesystem::copy_file(path, copy);
  {
    const SessionReader whole(copy);
    EXPECT_TRUE(whole.recovered());
    EXPECT_FALSE(whole.closed_cleanly());
    EXPECT_EQ(whole.frame_count(), 200);
  }
  std::filesystem::resize_file(copy, std::filesystem::file_size(copy) / 2);
  expect_message(open_and_read_everything(copy), copy, "truncated or damaged");
  EXPECT_TRUE(w.close("user stop"));
}

TEST(SessionDamage, ForeignHdf5File) {
  TempDir dir;
  const std::string path = dir.file("foreign.h5");
  write_foreign(path, nullptr);
  expect_message(open_and_read_everything(path), path,
                 "not a metrack session (format attribute missing)");
}

TEST(SessionDamage, OtherFormatAndNewerVersion) {
  TempDir dir;
  const std::string other = dir.file("other.h5");
  write_foreign(other, "acme-recording/3");
  expect_message(open_and_read_everything(other), other,
                 "not a metrack session (format is \"acme-recording/3\")");
  const std::string newer = dir.file("newer.h5");
  write_foreign(newer, "metrack-session/2");
  expect_message(open_and_read_everything(newer), newer,
                 "unsupported session format \"metrack-session/2\"");
}

TEST(SessionDamage, TextFileAndMissingFile) {
  TempDir dir;
  const std::string text = dir.file("session.h5");
  std::ofstream(text) << "time_s\tA0-S0\n0.02\t0.31\n";
  expect_message(open_and_read_everything(text), text, "not an HDF5 file");
  const std::string empty = dir.file("empty.h5");
  std::ofstream{empty};
  expect_message(open_and_read_everything(empty), empty, "not an HDF5 file");
  const std::string missing = dir.file("missing.h5");
  expect_message(open_and_read_everything(missing), missing, "no such file");
}

// Issue 9: a session with one bit flipped in its superblock (byte 31, in the
// end-of-file address) hung `process --session` inside H5Fopen for over 120 s.
TEST(SessionDamage, AFlippedBitInTheSuperblockIsRefusedAtOnce) {
  TempDir dir;
  const std::string good = dir.file("good.h5");
  write_closed_session(good, 20);
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  for (const int bit : {0, 4, 7}) {
    std::string flipped = bytes;
    flipped[31] = static_cast<char>(flipped[31] ^ (1 << bit));
    const std::string path = dir.file("flip" + std::to_string(bit) + ".h5");
    std::ofstream(path, std::ios::binary) << flipped;
    const auto t0 = std::chrono::steady_clock::now();
    expect_message(open_and_read_everything(path), path,
                   "truncated or damaged (the HDF5 superblock's checksum");
    // A hang guard, not a benchmark: failing takes milliseconds.
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  }
}

// A single-bit flip at every byte of the first 4 KB of a small session (bit 0
// at even offsets, bit 7 at odd ones):
// it opens and reads, or it fails with a metrack::Error naming the file.
// Never another exception, never a hang.
TEST(SessionDamage, EveryBitFlipInTheFirst4KbIsOpenedOrRefusedByName) {
  TempDir dir;
  const std::string good = dir.file("good.h5");
  write_closed_session(good, 20);
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  ASSERT_GT(bytes.size(), 4096u);
  const std::string path = dir.file("flipped.h5");
  int refused = 0, opened = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t offset = 0; offset < 4096; ++offset)
    for (const int bit : {offset % 2 == 0 ? 0 : 7}) {
      std::string flipped = bytes;
      flipped[offset] = static_cast<char>(flipped[offset] ^ (1 << bit));
      std::filesystem::remove(path);
      std::ofstream(path, std::ios::binary) << flipped;
      std::string msg;
      try {
        msg = open_and_read_everything(path);
      } catch (const std::exception& e) {
        ADD_FAILURE() << "offset " << offset << " bit " << bit << ": " << e.what();
      }
      if (msg.empty()) {
        ++opened;
      } else {
        ++refused;
        EXPECT_EQ(msg.rfind(path + ": ", 0), 0u)
            << "offset " << offset << " bit " << bit << ": " << msg;
      }
    }
  std::printf("bit flips: %d refused by name, %d opened (flips in unused or data bytes)\n", refused,
              opened);
  EXPECT_GT(refused, 1000);  // the flips really hit metadata (about 1800 of 4096 here)
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(120));  // hang guard
}

// Found by fuzzing: the length of /rig_json's variable-length string lives in
// its data block, without checksum; a damaged one claimed 1.8 GB, which HDF5
// allocated and zeroed (16 s, 1.8 GB of memory) before failing.
TEST(SessionDamage, AStringClaimingMoreBytesThanTheFileIsRefusedAtOnce) {
  TempDir dir;
  const std::string path = dir.file("long.h5");
  write_closed_session(path, 20);
  haddr_t at = HADDR_UNDEF;
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t ds = H5Dopen2(f, "/rig_json", H5P_DEFAULT);
    at = H5Dget_offset(ds);
    H5Dclose(ds);
    H5Fclose(f);
  }
  ASSERT_NE(at, HADDR_UNDEF);
  {
    std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(static_cast<std::streamoff>(at));
    const std::uint32_t huge = 1797393610u;  // the fuzzer's value
    file.write(reinterpret_cast<const char*>(&huge), 4);
  }
  const auto t0 = std::chrono::steady_clock::now();
  expect_message(open_and_read_everything(path), path,
                 "claims 1797393610 bytes, more than the whole file");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));  // a hang guard
}

}  // namespace
}  // namespace metrack::io
