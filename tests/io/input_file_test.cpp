// Every reader of a user's file says what is wrong with it, naming it
// (io/input_file.h): issue 9 saw "basic_filebuf::underflow error reading the
// file: Is a directory" for a folder given as a file.
#include "io/input_file.h"

#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>

#include "io/audio_file.h"
#include "io/calibration_json.h"
#include "io/distances_tsv.h"
#include "io/reference_tsv.h"
#include "io/review/annotations.h"
#include "io/rig_json.h"
#include "io/session_h5/calibration_set.h"
#include "io/session_h5/characterization_session.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

TEST(InputFile, AFolderMissingFileOrDanglingLinkIsNamedByEveryReader) {
  test::TempDir dir;
  const std::string folder = dir.file("a folder");
  std::filesystem::create_directory(folder);
  std::filesystem::create_symlink(dir.file("gone.json"), dir.file("dangling.json"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {folder, "is a folder, not a file"},
      {dir.file("none.json"), "no such file"},
      {dir.file("dangling.json"), "a symlink to a file that does not exist"}};
  for (const auto& [path, why] : cases) {
    const std::vector<std::string> messages = {
        test::error_message([&] { read_rig_file(path); }),
        test::error_message([&] { read_calibration_file(path); }),
        test::error_message([&] { read_reference_tsv(path); }),
        test::error_message([&] { read_distances_tsv(path); }),
        test::error_message([&] { AudioReader a(path); }),
    };
    for (const auto& msg : messages) {
      EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
      EXPECT_NE(msg.find(why), std::string::npos) << msg;
    }
  }
  // The session reader has its own words for these, also naming the file.
  const std::string msg = test::error_message([&] { SessionReader r(folder); });
  EXPECT_EQ(msg.rfind(folder + ": not a regular file", 0), 0u) << msg;
}

// A FIFO (reading it blocks until a writer comes), a device (/dev/zero never
// ends) or a folder given where a file belongs: every kind of reader refuses
// it at once, with one message that starts with the name the user gave.
TEST(InputFile, AFifoADeviceOrAFolderIsRefusedAtOnceByEveryReader) {
  test::TempDir dir;
  const auto fifo = [&](const std::string& name) {
    const std::string p = dir.file(name);
    EXPECT_EQ(mkfifo(p.c_str(), 0600), 0) << p;
    return p;
  };
  const auto device = [&](const std::string& name) {
    const std::string p = dir.file(name);
    std::filesystem::create_symlink("/dev/zero", p);
    return p;
  };
  const auto folder = [&](const std::string& name) {
    const std::string p = dir.file(name);
    std::filesystem::create_directory(p);
    return p;
  };
  using Maker = std::function<std::string(const std::string&)>;
  const std::vector<Maker> makers = {fifo, device, folder};
  using Reader = std::function<void(const std::string&)>;
  const std::vector<std::pair<std::string, Reader>> readers = {
      {".json", [](const std::string& p) { read_rig_file(p); }},
      {".cal.json", [](const std::string& p) { read_calibration_file(p); }},
      {".ref.tsv", [](const std::string& p) { read_reference_tsv(p); }},
      {".dist.tsv", [](const std::string& p) { read_distances_tsv(p); }},
      {".wav", [](const std::string& p) { AudioReader a(p); }},
      {".h5", [](const std::string& p) { SessionReader r(p); }},
      {".set.h5", [](const std::string& p) { read_calibration_set(p); }},
      {".char.h5", [](const std::string& p) { CharacterizationSessionReader r(p); }},
  };
  int n = 0;
  for (const auto& [ext, read] : readers) {
    for (const auto& make : makers) {
      const std::string path = make("f" + std::to_string(n++) + ext);
      const auto t0 = std::chrono::steady_clock::now();
      const std::string msg = test::error_message([&] { read(path); });
      const double took_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
      EXPECT_TRUE(msg.find("not a regular file") != std::string::npos ||
                  msg.find("is a folder") != std::string::npos)
          << msg;
      EXPECT_LT(took_s, 1.0) << msg;
    }
  }
  // Annotations: the sidecar beside a session (io/review/annotations.h).
  for (const auto& make : makers) {
    const std::string session = dir.file("s" + std::to_string(n++) + ".h5");
    const std::string sidecar =
        make(std::filesystem::path(annotations_path(session)).filename().string());
    const std::string msg = test::error_message([&] { read_annotations(session, "x"); });
    EXPECT_EQ(msg.rfind(sidecar + ": ", 0), 0u) << msg;
  }
}

TEST(InputFile, ATableLargerThanTheLimitIsNotRead) {
  test::TempDir dir;
  const std::string path = dir.file("huge.tsv");
  {
    std::ofstream f(path);
    f << "time_s\tA0-S0\n";
  }
  // Sparse: no disk space used, but the size a reader would have to read.
  std::filesystem::resize_file(path, kMaxTableBytes + 1);
  for (const std::string& msg : {test::error_message([&] { read_distances_tsv(path); }),
                                 test::error_message([&] { read_reference_tsv(path); })}) {
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find("more than the 1024 MB"), std::string::npos) << msg;
  }
}

TEST(InputFile, AnOversizedTextFileIsNotReadIn) {
  test::TempDir dir;
  {
    std::ofstream f(dir.file("big.json"));
    f << std::string(2000, ' ');
  }
  const std::string msg =
      test::error_message([&] { read_text_input(dir.file("big.json"), "rig file", 1000); });
  EXPECT_NE(msg.find("2000 bytes"), std::string::npos) << msg;
}

}  // namespace
}  // namespace metrack::io
