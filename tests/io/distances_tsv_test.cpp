#include "io/distances_tsv.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "core/sim/hardware.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

TEST(DistancesTsv, PairNamesInRigOrder) {
  EXPECT_EQ(pair_names(sim::default_rig()),
            (std::vector<std::string>{"A0-S0", "A0-S1", "A0-S2", "A0-S3", "A1-S0", "A1-S1", "A1-S2",
                                      "A1-S3"}));
}

TEST(DistancesTsv, RoundTripWithNa) {
  test::TempDir dir;
  {
    DistancesWriter w(dir.file("d.tsv"), {"A0-S0", "A0-S1"});
    w.write(0.0226876, {0.3123456, std::nan("")});
    w.write(0.0333542, {0.31, 0.2});
    w.close();
  }
  std::ifstream in(dir.file("d.tsv"));
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "time_s\tA0-S0\tA0-S1");
  EXPECT_EQ(first, "0.022688\t0.3123456\tn/a");
  const DistanceTable t = read_distances_tsv(dir.file("d.tsv"));
  ASSERT_EQ(t.time_s.size(), 2u);
  EXPECT_EQ(t.pair_index("A0-S1"), 1);
  EXPECT_DOUBLE_EQ(t.distance_m[0][0], 0.3123456);
  EXPECT_TRUE(std::isnan(t.distance_m[1][0]));
  EXPECT_DOUBLE_EQ(t.distance_m[1][1], 0.2);
}

// A table whose third line is `row` (after a header and a valid line) is
// refused, the message naming the file and then `expected`.
struct RowCase {
  const char* row;
  const char* expected;
};
template <std::size_t N>
void expect_rows_refused(const test::TempDir& dir, const RowCase (&cases)[N]) {
  for (const auto& c : cases) {
    std::ofstream(dir.file("d.tsv")) << "time_s\tA0-S0\tA0-S1\n0.05\t0.3\t0.2\n" << c.row << "\n";
    const std::string msg = test::error_message([&] { read_distances_tsv(dir.file("d.tsv")); });
    EXPECT_NE(msg.find(dir.file("d.tsv") + ": " + c.expected), std::string::npos)
        << c.row << ": " << msg;
  }
}

// -1e308 was accepted (and broke evaluate's table); a shuffled table would
// break the reference interpolation, which needs ascending times.
TEST(DistancesTsv, NegativeNonFiniteAndUnorderedValuesAreRefusedByLineAndColumn) {
  const RowCase cases[] = {
      {"0.1\t-1e308\t0.2", "line 3, column A0-S0: -1e308 is negative, not a distance"},
      {"0.1\t-0.001\t0.2", "line 3, column A0-S0: -0.001 is negative"},
      {"0.1\t0.3\tinf", "line 3, column A0-S1: inf is not a finite number"},
      {"0.1\t0.3\tnan", "line 3, column A0-S1: nan is not a finite number"},
      {"0.1\t0.3\t1e400", "line 3, column A0-S1: \"1e400\" is not a number"},
      {"0.0\t0.3\t0.2", "line 3: time_s 0.0 does not increase"},
      {"n/a\t0.3\t0.2", "line 3: time_s is n/a"},
  };
  test::TempDir dir;
  expect_rows_refused(dir, cases);
  std::ofstream(dir.file("twice.tsv")) << "time_s\tA0-S0\tA0-S0\n";
  EXPECT_NE(
      test::error_message([&] { read_distances_tsv(dir.file("twice.tsv")); }).find("appears twice"),
      std::string::npos);
}

// A distance of 1e308 m made evaluate print MAE "inf": every number in the
// table is a distance of core/plausible_range.h's (0, 10] m, and every time
// lies in its time_s range.
TEST(DistancesTsv, DistancesAndTimesOutsideThePlausibleRangeAreRefused) {
  const RowCase cases[] = {
      {"0.1\t1e308\t0.2",
       "line 3, column A0-S0: 1e+308 is outside the plausible range of "
       "distance_m, (0, 10] m"},
      {"0.1\t0.3\t10.5", "line 3, column A0-S1: 10.5 is outside the plausible range"},
      {"0.1\t0\t0.2", "line 3, column A0-S0: 0 is outside the plausible range"},
      {"1e300\t0.3\t0.2", "line 3: time_s: 1e+300 is outside the plausible range of time_s"},
  };
  test::TempDir dir;
  expect_rows_refused(dir, cases);
  std::ofstream(dir.file("ok.tsv")) << "time_s\tA0-S0\n0.05\t10\n0.1\tn/a\n";
  EXPECT_EQ(read_distances_tsv(dir.file("ok.tsv")).distance_m[0].size(), 2u);
}

}  // namespace
}  // namespace metrack::io
