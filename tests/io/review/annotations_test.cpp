// Review annotations (io/review/annotations.h): a sidecar beside the session
// that reads back what was added, in order; the session's bytes never change;
// a sidecar of another recording and a damaged one are refused by name and
// left as they are.
#include "io/review/annotations.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <latch>
#include <set>
#include <thread>
#include <vector>

#include "core/error.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/files.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::io::Annotation;
using metrack::io::annotations_path;
using metrack::io::append_annotation;
using metrack::io::read_annotations;
namespace fs = std::filesystem;

TEST(Annotations, AreAddedBesideTheSessionAndReadBackInOrder) {
  const metrack::test::TempDir dir;
  const std::string session = dir.file("walk.h5");
  metrack::test::record_sim_session({.path = session, .seconds = 2.0});
  const std::string created = metrack::io::SessionReader(session).created_utc();
  ASSERT_FALSE(created.empty());
  const std::string before = metrack::test::file_bytes(session);
  EXPECT_TRUE(read_annotations(session, created).empty());  // no sidecar yet

  const Annotation a =
      append_annotation(session, created, {0.5, 0.0, "  heel\tstrike\n", "ab", ""});
  EXPECT_EQ(a.label, "heel strike");  // one line, trimmed
  EXPECT_FALSE(a.created_utc.empty());
  const Annotation b =
      append_annotation(session, created, {1.25, 0.5, "stumble", "", "2026-12-16T10:00:00Z"});
  EXPECT_EQ(annotations_path(session), session + ".annotations.json");
  const auto back = read_annotations(session, created);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0], a);
  EXPECT_EQ(back[1], b);
  EXPECT_EQ(back[1].created_utc, "2026-12-16T10:00:00Z");
  // What was recorded is untouched, and no temporary file is left beside it.
  EXPECT_EQ(metrack::test::file_bytes(session), before);
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 2);

  // Bad annotations: refused, the sidecar as it was.
  const std::string sidecar = metrack::test::file_bytes(annotations_path(session));
  for (const Annotation& bad :
       {Annotation{1.0, 0.0, " \n ", "", ""}, Annotation{-1.0, 0.0, "x", "", ""},
        Annotation{std::nan(""), 0.0, "x", "", ""}, Annotation{1.0, -2.0, "x", "", ""}})
    EXPECT_THROW(append_annotation(session, created, bad), metrack::Error);
  EXPECT_EQ(metrack::test::file_bytes(annotations_path(session)), sidecar);
}

TEST(Annotations, ASidecarOfAnotherRecordingOrADamagedOneIsRefusedByName) {
  const metrack::test::TempDir dir;
  const std::string session = dir.file("walk.h5");
  metrack::test::record_sim_session({.path = session, .seconds = 1.0});
  const std::string created = metrack::io::SessionReader(session).created_utc();
  append_annotation(session, created, {0.2, 0.0, "start", "", ""});
  // The same file name, another recording (a session copied over this one).
  const std::string other = "1999-01-01T00:00:00Z";
  const std::string sidecar = metrack::test::file_bytes(annotations_path(session));
  const std::string msg = metrack::test::error_message([&] { read_annotations(session, other); });
  EXPECT_NE(msg.find("another recording"), std::string::npos) << msg;
  EXPECT_NE(msg.find(annotations_path(session)), std::string::npos) << msg;
  EXPECT_THROW(append_annotation(session, other, {0.3, 0.0, "x", "", ""}), metrack::Error);
  EXPECT_EQ(metrack::test::file_bytes(annotations_path(session)), sidecar);
  // Damaged: truncated JSON, a wrong format, a wrong type; each named.
  for (const std::string& text :
       {sidecar.substr(0, sidecar.size() / 2),
        std::string(R"({"format": "metrack-annotations/9", "session": {}, "annotations": []})"),
        std::string(R"({"format": "metrack-annotations/1", "session": {"file": "walk.h5", )"
                    R"("created_utc": ")" +
                    created + R"("}, "annotations": [{"onset_s": "x"}]})")}) {
    std::ofstream(annotations_path(session), std::ios::binary | std::ios::trunc) << text;
    const std::string m = metrack::test::error_message([&] { read_annotations(session, created); });
    EXPECT_NE(m.find(annotations_path(session)), std::string::npos) << m;
  }
}

// Concurrent appends (two reviewers, or the studio and `metrack annotate`)
// lose nothing: each append holds the sidecar's lock from reading it to the
// renamed new version (docs/user/formats/annotations.md). Two writers start
// at the same instant, a hundred times over.
TEST(Annotations, ConcurrentAppendsLoseNone) {
  const metrack::test::TempDir dir;
  const std::string session = dir.file("walk.h5");  // the sidecar never opens it
  const std::string created = "2026-12-16T10:02:11Z";
  constexpr int kTrials = 100, kWriters = 2;
  std::set<std::string> expected;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::latch go(kWriters);
    std::vector<std::string> errors(kWriters);
    std::vector<std::thread> writers;
    for (int w = 0; w < kWriters; ++w) {
      const std::string label = "trial " + std::to_string(trial) + " writer " + std::to_string(w);
      expected.insert(label);
      writers.emplace_back([&, w, label] {
        go.arrive_and_wait();
        errors[w] = metrack::test::error_message([&] {
          append_annotation(session, created, {1.0 * trial, 0.0, label, "", ""});
        });
      });
    }
    for (auto& t : writers) t.join();
    for (const auto& e : errors) ASSERT_EQ(e, "") << "trial " << trial;
    const auto back = read_annotations(session, created);
    ASSERT_EQ(back.size(), static_cast<std::size_t>(kWriters * (trial + 1)))
        << "an annotation was lost in trial " << trial;
  }
  std::set<std::string> labels;
  for (const auto& a : read_annotations(session, created)) labels.insert(a.label);
  EXPECT_EQ(labels, expected);
  // Nothing beside the sidecar: no lock or temporary file is left.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path()))
    names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"walk.h5.annotations.json"});
}

// A sidecar that is no regular file (a symlink to /dev/zero once made
// `annotate` read 4 GB; a FIFO would block it) or one too large to be a
// sidecar is refused at once, by name, and never replaced.
TEST(Annotations, ASidecarThatIsNoRegularFileOrTooLargeIsRefusedAtOnce) {
  const metrack::test::TempDir dir;
  const std::string created = "2026-12-16T10:02:11Z";
  const auto refused = [&](const std::string& session, const std::string& why) {
    const std::string sidecar = annotations_path(session);
    for (int k = 0; k < 2; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::string msg = metrack::test::error_message([&] {
        if (k == 0)
          read_annotations(session, created);
        else
          append_annotation(session, created, {1.0, 0.0, "x", "", ""});
      });
      const double took_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_EQ(msg.rfind(sidecar + ": ", 0), 0u) << msg;
      EXPECT_NE(msg.find(why), std::string::npos) << msg;
      EXPECT_LT(took_s, 1.0) << msg;
    }
  };
  const std::string zero = dir.file("zero.h5");
  fs::create_symlink("/dev/zero", annotations_path(zero));
  refused(zero, "not a regular file");
  EXPECT_TRUE(fs::is_symlink(annotations_path(zero)));  // left as it was

  const std::string fifo = dir.file("fifo.h5");
  ASSERT_EQ(mkfifo(annotations_path(fifo).c_str(), 0600), 0);
  refused(fifo, "not a regular file");
  EXPECT_TRUE(fs::is_fifo(annotations_path(fifo)));

  const std::string folder = dir.file("folder.h5");
  fs::create_directory(annotations_path(folder));
  refused(folder, "is a folder");

  // 17 MB of spaces: valid JSON whitespace, but no sidecar is that large.
  const std::string big = dir.file("big.h5");
  {
    std::ofstream f(annotations_path(big), std::ios::binary);
    f << std::string(17u << 20, ' ');
  }
  refused(big, "bytes, more than");
  EXPECT_EQ(fs::file_size(annotations_path(big)), 17u << 20);
}

}  // namespace
