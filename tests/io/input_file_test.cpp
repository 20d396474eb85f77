// Every reader of a user's file says what is wrong with it, naming it
// (io/input_file.h): issue 9 saw "basic_filebuf::underflow error reading the
// file: Is a directory" for a folder given as a file.
#include "io/input_file.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "io/audio_file.h"
#include "io/calibration_json.h"
#include "io/distances_tsv.h"
#include "io/reference_tsv.h"
#include "io/rig_json.h"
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
