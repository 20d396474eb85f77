// The CSV export (io/export/csv_export.h) read back against the session's own
// stored values: every number exactly (shortest round-trip decimals), the
// reason names the session format documents, the time range and the pair
// selection; and the file rules (an existing file only with force, never the
// session itself under any name, a damaged session refused by name).
#include "io/export/csv_export.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "io/session_h5/session_reader.h"
#include "tests/io/export/export_test_sessions.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

namespace fs = std::filesystem;

std::string walk_session() {
  return test::recorded_session({"walk.h5", "P-01", "treadmill walk", 1, 8.0});
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out(1);
  for (const char c : line) {
    if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

Csv read_csv(const std::string& path) {
  std::istringstream in(test::file_bytes(path));
  Csv csv;
  std::string line;
  EXPECT_TRUE(std::getline(in, line)) << path << ": empty";
  csv.header = split_commas(line);
  while (std::getline(in, line)) {
    csv.rows.push_back(split_commas(line));
    EXPECT_EQ(csv.rows.back().size(), csv.header.size()) << "row " << csv.rows.size();
  }
  return csv;
}

// The number a field spells; NaN for n/a. from_chars: no locale involved.
double number(const std::string& field) {
  if (field == "n/a") return NAN;
  double v = 0.0;
  const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
  EXPECT_TRUE(r.ec == std::errc() && r.ptr == field.data() + field.size())
      << "not a number: \"" << field << "\"";
  return v;
}

// Same double, or both missing.
void expect_same(double expected, const std::string& field, const std::string& where) {
  if (std::isnan(expected)) {
    EXPECT_EQ(field, "n/a") << where;
  } else {
    EXPECT_EQ(number(field), expected) << where << ": \"" << field << "\"";
  }
}

// The names docs/user/formats/session-format.md gives the reason codes.
const std::vector<std::string> kReasonNames = {
    "valid",     "window filling",        "NaN or Inf input",   "clipping",    "coil silent",
    "no signal", "no signal above noise", "not a dipole field", "out of range"};

// Checks every row of `csv` against frames [first, first + rows) of `s`.
void expect_matches_session(const Csv& csv, const SessionData& s,
                            const std::vector<std::string>& pairs, std::int64_t first) {
  const auto& names = s.layout.pair_names;
  ASSERT_EQ(csv.header.size(), 1 + 5 * pairs.size());
  ASSERT_EQ(csv.header[0], "time_s");
  std::vector<std::size_t> index;
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const std::string& n = pairs[c];
    EXPECT_EQ(csv.header[1 + 5 * c], n + "_distance_m");
    EXPECT_EQ(csv.header[2 + 5 * c], n + "_reference_m");
    EXPECT_EQ(csv.header[3 + 5 * c], n + "_error_m");
    EXPECT_EQ(csv.header[4 + 5 * c], n + "_valid");
    EXPECT_EQ(csv.header[5 + 5 * c], n + "_reason");
    index.push_back(
        static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin()));
    ASSERT_LT(index.back(), names.size()) << n;
  }
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& row = csv.rows[r];
    const std::int64_t f = first + static_cast<std::int64_t>(r);
    ASSERT_LT(f, s.frame_count());
    const std::string where = "row " + std::to_string(r + 1);
    expect_same(s.time_s[f], row[0], where + " time_s");
    for (std::size_t c = 0; c < pairs.size(); ++c) {
      const std::size_t p = index[c];
      const std::uint8_t code = s.reason[p][f];
      const double d = code == 0 ? s.distance_m[p][f] : NAN;
      const double ref = s.reference_distance_m[p][f];
      expect_same(d, row[1 + 5 * c], where + " " + pairs[c] + " distance");
      expect_same(ref, row[2 + 5 * c], where + " " + pairs[c] + " reference");
      expect_same(d - ref, row[3 + 5 * c], where + " " + pairs[c] + " error");
      EXPECT_EQ(row[4 + 5 * c], code == 0 ? "1" : "0") << where;
      ASSERT_LT(code, kReasonNames.size()) << where;
      EXPECT_EQ(row[5 + 5 * c], kReasonNames[code]) << where;
    }
  }
}

TEST(CsvExport, WholeSessionReadsBackExactly) {
  test::TempDir dir;
  const std::string session = walk_session();
  CsvExportOptions o;
  o.session_path = session;
  o.out_path = dir.file("walk.csv");
  const CsvExportResult result = export_csv(o);
  const SessionData s = SessionReader(session).read_all();
  EXPECT_TRUE(result.reference);
  EXPECT_EQ(result.pairs, s.layout.pair_names);
  EXPECT_EQ(result.rows, s.frame_count());
  const Csv csv = read_csv(o.out_path);
  ASSERT_EQ(static_cast<std::int64_t>(csv.rows.size()), s.frame_count());
  expect_matches_session(csv, s, s.layout.pair_names, 0);
  // The session has both kinds of estimate, so both branches were compared.
  std::size_t valid = 0, invalid = 0, reference = 0;
  for (std::size_t p = 0; p < s.reason.size(); ++p)
    for (std::int64_t f = 0; f < s.frame_count(); ++f) {
      (s.reason[p][f] == 0 ? valid : invalid) += 1;
      reference += std::isnan(s.reference_distance_m[p][f]) ? 0 : 1;
    }
  std::printf("%lld frames x %zu pairs: %zu valid, %zu invalid, %zu with a reference\n",
              static_cast<long long>(s.frame_count()), s.reason.size(), valid, invalid, reference);
  EXPECT_GT(valid, 0u);
  EXPECT_GT(reference, 0u);
  // No temporary file is left beside it.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(CsvExport, TimeRangeAndPairSelection) {
  test::TempDir dir;
  const std::string session = walk_session();
  const SessionData s = SessionReader(session).read_all();
  CsvExportOptions o;
  o.session_path = session;
  o.out_path = dir.file("part.csv");
  o.from_s = 1.0;
  o.to_s = 2.5;
  o.pairs = {"A1-S2", "A0-S0"};  // the order given is the column order
  const CsvExportResult result = export_csv(o);
  std::int64_t first = 0, count = 0;
  while (s.time_s[first] < 1.0) ++first;
  for (std::int64_t f = first; f < s.frame_count() && s.time_s[f] <= 2.5; ++f) ++count;
  EXPECT_EQ(result.rows, count);
  const Csv csv = read_csv(o.out_path);
  ASSERT_EQ(static_cast<std::int64_t>(csv.rows.size()), count);
  expect_matches_session(csv, s, o.pairs, first);
  EXPECT_GE(number(csv.rows.front()[0]), 1.0);
  EXPECT_LE(number(csv.rows.back()[0]), 2.5);

  // Open ends: NaN and infinities mean the whole session on that side.
  o.out_path = dir.file("tail.csv");
  o.from_s = 7.0;
  o.to_s = NAN;
  o.pairs = {};
  const CsvExportResult tail = export_csv(o);
  const Csv tail_csv = read_csv(o.out_path);
  EXPECT_EQ(number(tail_csv.rows.back()[0]), s.time_s.back());
  EXPECT_EQ(tail.rows, static_cast<std::int64_t>(tail_csv.rows.size()));

  // A pair the session does not have, a pair twice, a range without frames.
  o.out_path = dir.file("bad.csv");
  o.from_s = NAN;
  o.pairs = {"A0-S9"};
  EXPECT_NE(test::error_message([&] { export_csv(o); }).find("no pair A0-S9"), std::string::npos);
  o.pairs = {"A0-S0", "A0-S0"};
  EXPECT_NE(test::error_message([&] { export_csv(o); }).find("twice"), std::string::npos);
  o.pairs = {};
  o.from_s = 100.0;
  o.to_s = 200.0;
  EXPECT_NE(test::error_message([&] { export_csv(o); }).find("no frame between"),
            std::string::npos);
  o.from_s = 3.0;
  o.to_s = 2.0;
  EXPECT_NE(test::error_message([&] { export_csv(o); }).find("empty"), std::string::npos);
  EXPECT_FALSE(fs::exists(o.out_path));
}

TEST(CsvExport, ExistingFileOnlyWithForce) {
  test::TempDir dir;
  CsvExportOptions o;
  o.session_path = walk_session();
  o.out_path = dir.file("mine.csv");
  std::ofstream(o.out_path) << "my own notes\n";
  const std::string message = test::error_message([&] { export_csv(o); });
  EXPECT_NE(message.find(o.out_path), std::string::npos) << message;
  EXPECT_EQ(test::file_bytes(o.out_path), "my own notes\n");
  o.force = true;
  export_csv(o);
  EXPECT_EQ(read_csv(o.out_path).header[0], "time_s");
}

TEST(CsvExport, NeverOverTheSessionEvenForced) {
  test::TempDir dir;
  // A copy of its own: the shared session must survive a failing test too.
  const std::string session = dir.file("walk.h5");
  fs::copy_file(walk_session(), session);
  const std::string before = test::file_bytes(session);
  CsvExportOptions o;
  o.session_path = session;
  o.force = true;
  o.out_path = session;  // the same name
  EXPECT_NE(test::error_message([&] { export_csv(o); }), "");
  // The same file under a .csv name (a symlink) and a hard link.
  o.out_path = dir.file("link.csv");
  fs::create_symlink(session, o.out_path);
  EXPECT_NE(test::error_message([&] { export_csv(o); }), "");
  o.out_path = dir.file("hard.csv");
  fs::create_hard_link(session, o.out_path);
  EXPECT_NE(test::error_message([&] { export_csv(o); }), "");
  EXPECT_EQ(test::file_bytes(session), before);
}

TEST(CsvExport, DamagedOrForeignSessionRefusedByName) {
  test::TempDir dir;
  CsvExportOptions o;
  o.out_path = dir.file("out.csv");
  o.session_path = test::truncated_copy(walk_session(), dir.file("cut.h5"));
  std::string message = test::error_message([&] { export_csv(o); });
  std::printf("refused: %s\n", message.c_str());
  EXPECT_NE(message.find(o.session_path), std::string::npos) << message;
  o.session_path = dir.file("notes.h5");
  std::ofstream(o.session_path) << "subject,task\nP01,walk\n";
  message = test::error_message([&] { export_csv(o); });
  std::printf("refused: %s\n", message.c_str());
  EXPECT_NE(message.find(o.session_path), std::string::npos) << message;
  o.session_path = dir.file("missing.h5");
  message = test::error_message([&] { export_csv(o); });
  EXPECT_NE(message.find(o.session_path), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(o.out_path));
  // Nothing but the inputs made here is left in the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 2);
}

TEST(CsvTable, GenericWriterQuotesAndRefuses) {
  test::TempDir dir;
  const std::string path = dir.file("gait.csv");
  write_csv_table(
      path, {"stride", "length_m", "note"},
      {{"1", format_number(1.25), "left, heel"}, {"2", format_number(NAN), "say \"hi\""}});
  EXPECT_EQ(test::file_bytes(path),
            "stride,length_m,note\n1,1.25,\"left, heel\"\n2,n/a,\"say \"\"hi\"\"\"\n");
  // An existing file only with force; a row of the wrong width writes nothing.
  EXPECT_NE(test::error_message([&] { write_csv_table(path, {"a"}, {{"1"}}); }), "");
  write_csv_table(path, {"a"}, {{"1"}}, {.inputs = {}, .force = true});
  EXPECT_EQ(test::file_bytes(path), "a\n1\n");
  const std::string other = dir.file("other.csv");
  EXPECT_NE(test::error_message([&] { write_csv_table(other, {"a", "b"}, {{"1"}}); }), "");
  EXPECT_FALSE(fs::exists(other));
  EXPECT_NE(test::error_message([&] { write_csv_table(dir.file("x.wav"), {"a"}, {}); }), "");
}

TEST(CsvTable, NumbersRoundTripWithoutLocale) {
  for (const double v : {0.1, 1.0 / 3.0, 0.4659313, 1e-300, 123456789.125, -0.0, 5e-324}) {
    const std::string text = format_number(v);
    EXPECT_EQ(text.find(','), std::string::npos) << text;
    EXPECT_EQ(number(text), v) << text;
  }
  EXPECT_EQ(format_number(NAN), "n/a");
}

}  // namespace
}  // namespace metrack::io
