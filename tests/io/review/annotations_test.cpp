// Review annotations (io/review/annotations.h): a sidecar beside the session
// that reads back what was added, in order; the session's bytes never change;
// a sidecar of another recording and a damaged one are refused by name and
// left as they are.
#include "io/review/annotations.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

}  // namespace
