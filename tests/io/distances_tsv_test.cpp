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
            (std::vector<std::string>{"A0-S0", "A0-S1", "A0-S2", "A0-S3", "A1-S0", "A1-S1",
                                      "A1-S2", "A1-S3"}));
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

}  // namespace
}  // namespace metrack::io
