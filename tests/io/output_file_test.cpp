// The safe-write path every command uses (io/output_file.h): an output never
// replaces an input, an existing file only when forced, and a file appears
// complete or not at all.
#include "io/output_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

namespace fs = std::filesystem;

void put(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Names in the folder other than `keep`: leftovers of a run.
std::vector<std::string> others(const test::TempDir& dir, std::vector<std::string> keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    if (std::find(keep.begin(), keep.end(), name) == keep.end()) out.push_back(name);
  }
  return out;
}

// ---------------------------------------------------------------- inputs ---

TEST(OutputFile, NeverAnInputOfTheRunUnderAnyName) {
  test::TempDir dir;
  const std::string input = dir.file("raw.wav");
  put(input, "precious");
  fs::create_symlink(input, dir.file("link.wav"));
  ASSERT_EQ(::link(input.c_str(), dir.file("hard.wav").c_str()), 0);
  const std::string other_spelling = (dir.path() / "." / "raw.wav").string();
  for (const std::string& out :
       {input, dir.file("link.wav"), dir.file("hard.wav"), other_spelling}) {
    for (bool force : {false, true}) {
      const std::string msg =
          test::error_message([&] { OutputFile f(out, {input}, force, FileKind::kAny, "--out"); });
      EXPECT_NE(msg.find("an output never replaces an input"), std::string::npos)
          << out << ": " << msg;
      EXPECT_NE(msg.find(out), std::string::npos) << msg;
    }
  }
  EXPECT_EQ(test::file_bytes(input), "precious");
  EXPECT_EQ(others(dir, {"raw.wav", "link.wav", "hard.wav"}), std::vector<std::string>{});
}

TEST(OutputFile, SamePathCatchesOutputsThatDoNotExistYet) {
  test::TempDir dir;
  EXPECT_TRUE(same_path(dir.file("a.tsv"), (dir.path() / "x" / ".." / "a.tsv").string()));
  EXPECT_FALSE(same_path(dir.file("a.tsv"), dir.file("b.tsv")));
  EXPECT_FALSE(same_file(dir.file("a.tsv"), dir.file("a.tsv")));  // same_file needs a file
}

// ------------------------------------------------------- existing files ---

TEST(OutputFile, AnExistingFileIsRefusedUnlessForced) {
  test::TempDir dir;
  const std::string path = dir.file("d.tsv");
  put(path, "old");
  EXPECT_NE(test::error_message([&] {
              OutputFile f(path, {}, false, FileKind::kTsv);
            }).find("exists; choose another name (--force replaces it)"),
            std::string::npos);
  EXPECT_EQ(test::file_bytes(path), "old");
  write_text_output(path, "new", {}, /*force=*/true, FileKind::kTsv);
  EXPECT_EQ(test::file_bytes(path), "new");
  EXPECT_EQ(others(dir, {"d.tsv"}), std::vector<std::string>{});
}

TEST(OutputFile, ASessionIsNeverReplacedEvenWhenForcedCallersAsk) {
  test::TempDir dir;
  put(dir.file("s.h5"), "a recording");
  const std::string msg = test::error_message(
      [&] { check_output_path(dir.file("s.h5"), {}, false, FileKind::kSession, "--out"); });
  EXPECT_NE(msg.find("never overwrites a recording"), std::string::npos) << msg;
}

// ------------------------------------------------- complete or not at all ---

TEST(OutputFile, UntilCommittedTheOldFileIsUntouchedAndNothingIsLeftBehind) {
  test::TempDir dir;
  const std::string path = dir.file("d.tsv");
  put(path, "old");
  {
    OutputFile out(path, {}, true, FileKind::kTsv);
    put(out.temp_path(), "half of the new");
    EXPECT_EQ(fs::path(out.temp_path()).parent_path(),
              dir.path());  // same folder: rename is atomic
    EXPECT_EQ(test::file_bytes(path), "old");
    // an error or a cancel: the OutputFile goes out of scope uncommitted
  }
  EXPECT_EQ(test::file_bytes(path), "old");
  EXPECT_EQ(others(dir, {"d.tsv"}), std::vector<std::string>{});
  // The same for a new file: no partial one appears.
  {
    OutputFile out(dir.file("new.tsv"), {}, false, FileKind::kTsv);
    put(out.temp_path(), "x");
  }
  EXPECT_FALSE(fs::exists(dir.file("new.tsv")));
  EXPECT_EQ(others(dir, {"d.tsv"}), std::vector<std::string>{});
}

TEST(OutputFile, CommitRefusesAFileThatAppearedMeanwhile) {
  test::TempDir dir;
  const std::string path = dir.file("d.tsv");
  OutputFile out(path, {}, false, FileKind::kTsv);
  put(out.temp_path(), "mine");
  put(path, "someone else's");  // e.g. a second run finished first
  EXPECT_NE(
      test::error_message([&] { out.commit(); }).find("appeared while metrack was writing it"),
      std::string::npos);
  EXPECT_EQ(test::file_bytes(path), "someone else's");
  EXPECT_EQ(others(dir, {"d.tsv"}), std::vector<std::string>{});
}

TEST(OutputFile, ForcedOverASymlinkReplacesItsTargetAndKeepsTheLink) {
  test::TempDir dir;
  put(dir.file("real.tsv"), "old");
  fs::create_symlink(dir.file("real.tsv"), dir.file("link.tsv"));
  write_text_output(dir.file("link.tsv"), "new", {}, true, FileKind::kTsv);
  EXPECT_TRUE(fs::is_symlink(dir.file("link.tsv")));
  EXPECT_EQ(test::file_bytes(dir.file("real.tsv")), "new");
}

TEST(OutputFile, CommitKeepingBackupKeepsTheOldBytes) {
  test::TempDir dir;
  const std::string rig = dir.file("rig.json");
  put(rig, "version 1");
  std::vector<std::string> backups;
  for (const char* text : {"version 2", "version 3"}) {
    OutputFile out(rig, {}, true, FileKind::kJson);
    put(out.temp_path(), text);
    backups.push_back(out.commit_keeping_backup());
  }
  EXPECT_EQ(test::file_bytes(rig), "version 3");
  ASSERT_EQ(backups.size(), 2u);
  EXPECT_NE(backups[0], backups[1]);  // the same second: "-2" appended
  EXPECT_EQ(test::file_bytes(backups[0]), "version 1");
  EXPECT_EQ(test::file_bytes(backups[1]), "version 2");
  EXPECT_EQ(backups[0].rfind(rig + ".bak-", 0), 0u) << backups[0];
}

// ----------------------------------------------------------------- names ---

TEST(OutputFile, AnExtensionOfAnotherKindIsRefused) {
  test::TempDir dir;
  const auto refused = [&](const std::string& name, FileKind kind) {
    return !test::error_message([&] {
              check_output_path(dir.file(name), {}, false, kind);
            }).empty();
  };
  EXPECT_TRUE(refused("d.wav", FileKind::kTsv));
  EXPECT_TRUE(refused("d.h5", FileKind::kTsv));
  EXPECT_TRUE(refused("cal.tsv", FileKind::kJson));
  EXPECT_TRUE(refused("s.wav", FileKind::kSession));
  EXPECT_TRUE(refused("x.json", FileKind::kAudio));
  EXPECT_FALSE(refused("d.tsv", FileKind::kTsv));
  EXPECT_FALSE(refused("d.txt", FileKind::kTsv));  // an unknown extension is the user's choice
  EXPECT_FALSE(refused("s.H5", FileKind::kSession));
  EXPECT_FALSE(refused("x.flac", FileKind::kAudio));
}

TEST(OutputFile, FoldersAreNamedInTheMessage) {
  test::TempDir dir;
  EXPECT_NE(test::error_message([&] {
              check_output_path(dir.path().string(), {}, true, FileKind::kAny);
            }).find("is a folder"),
            std::string::npos);
  EXPECT_NE(test::error_message([&] {
              check_output_path(dir.file("no/such/d.tsv"), {}, false, FileKind::kTsv);
            }).find("does not exist"),
            std::string::npos);
  put(dir.file("f"), "");
  EXPECT_NE(test::error_message([&] {
              make_output_folder(dir.file("f"));
            }).find("is a file, expected a folder"),
            std::string::npos);
  make_output_folder(dir.file("a/b"));
  EXPECT_TRUE(fs::is_directory(dir.file("a/b")));
}

}  // namespace
}  // namespace metrack::io
