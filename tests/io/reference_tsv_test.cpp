#include "io/reference_tsv.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

TEST(ReferenceTsv, RoundTripAndInterpolation) {
  test::TempDir dir;
  {
    ReferenceWriter w(dir.file("r.tsv"), {"A0", "S0"}, true);
    for (int k = 0; k <= 10; ++k) {
      const double t = 0.01 * k;
      w.write(t, {Eigen::Vector3d(t, 0, 0), Eigen::Vector3d(0, 0.3, 0)},
              {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()});
    }
    w.close();
  }
  const ReferenceTrack track = read_reference_tsv(dir.file("r.tsv"));
  ASSERT_EQ(track.nodes, (std::vector<std::string>{"A0", "S0"}));
  ASSERT_EQ(track.time_s.size(), 11u);
  // Linear motion: interpolation is exact between samples.
  const auto d = reference_distances(track, 0, 1, {0.005, 0.0512, 0.1, 0.2});
  EXPECT_NEAR(d[0], std::hypot(0.005, 0.3), 1e-7);
  EXPECT_NEAR(d[1], std::hypot(0.0512, 0.3), 1e-7);
  EXPECT_NEAR(d[2], std::hypot(0.1, 0.3), 1e-7);
  EXPECT_TRUE(std::isnan(d[3]));  // past the end
}

TEST(ReferenceTsv, MissingSamplesAndLongGapsAreNotBridged) {
  test::TempDir dir;
  std::ofstream(dir.file("r.tsv")) << "time_s\tA0_x\tA0_y\tA0_z\n"
                                   << "0.00\t0\t0\t0\n"
                                   << "0.05\tn/a\tn/a\tn/a\n"
                                   << "0.09\t0.09\t0\t0\n"
                                   << "0.30\t0.30\t0\t0\n";
  const ReferenceTrack t = read_reference_tsv(dir.file("r.tsv"));
  const auto p = interpolate_positions(t, 0, {0.045, 0.2});
  EXPECT_NEAR(p[0].x(), 0.045, 1e-12);  // 0.09 s apart: bridged
  EXPECT_TRUE(std::isnan(p[1].x()));    // 0.21 s apart: not bridged
}

TEST(ReferenceTsv, BadFilesGiveClearMessages) {
  test::TempDir dir;
  std::ofstream(dir.file("nan.tsv")) << "time_s\tA0_x\tA0_y\tA0_z\n0\t0\t0\t0\n0.1\tnan\t0\t0\n";
  EXPECT_NE(test::error_message([&] {
              read_reference_tsv(dir.file("nan.tsv"));
            }).find("line 3, column A0_x: nan is not a finite number (write n/a"),
            std::string::npos);
  std::ofstream(dir.file("half.tsv")) << "time_s\tA0_x\tA0_y\n0\t0\t0\n1\t0\t0\n";
  EXPECT_NE(test::error_message([&] {
              read_reference_tsv(dir.file("half.tsv"));
            }).find("node A0 has no column A0_z"),
            std::string::npos);
  std::ofstream(dir.file("time.tsv")) << "time_s\tA0_x\tA0_y\tA0_z\n1\t0\t0\t0\n0.5\t0\t0\t0\n";
  EXPECT_NE(test::error_message([&] {
              read_reference_tsv(dir.file("time.tsv"));
            }).find("does not increase"),
            std::string::npos);
  std::ofstream(dir.file("ok.tsv")) << "time_s\tA0_x\tA0_y\tA0_z\n0\t0\t0\t0\n1\t0\t0\t0\n";
  const ReferenceTrack t = read_reference_tsv(dir.file("ok.tsv"));
  EXPECT_EQ(test::error_message([&] {
              require_reference_nodes(t, {"A0", "S2"}, "ok.tsv");
            }),
            "ok.tsv: no columns S2_x S2_y S2_z for node S2, which the rig needs");
}

TEST(ReferenceTsv, PositionsAndTimesOutsideThePlausibleRangeAreRefused) {
  test::TempDir dir;
  std::ofstream(dir.file("far.tsv")) << "time_s\tA0_x\tA0_y\tA0_z\n0\t0\t0\t0\n0.1\t0\t1e308\t0\n";
  std::string msg = test::error_message([&] { read_reference_tsv(dir.file("far.tsv")); });
  EXPECT_NE(msg.find("far.tsv: line 3, column A0_y: 1e+308 is outside the plausible range of "
                     "position_m, [-1000, 1000] m"),
            std::string::npos)
      << msg;
  std::ofstream(dir.file("late.tsv")) << "time_s\tA0_x\tA0_y\tA0_z\n0\t0\t0\t0\n1e300\t0\t0\t0\n";
  msg = test::error_message([&] { read_reference_tsv(dir.file("late.tsv")); });
  EXPECT_NE(msg.find("late.tsv: line 3: time_s: 1e+300 is outside the plausible range"),
            std::string::npos)
      << msg;
}

// Issue 9: junk in the quaternion columns was accepted while the same tokens
// in the position columns were refused.
TEST(ReferenceTsv, QuaternionColumnsAreReadAndCheckedLikePositions) {
  test::TempDir dir;
  const std::string header = "time_s\tA0_x\tA0_y\tA0_z\tA0_qw\tA0_qx\tA0_qy\tA0_qz\n";
  const std::string good = "0\t0\t0\t0\t1\t0\t0\t0\n";
  for (const char* junk : {"abc", "1,5", "nan", "inf", ""}) {
    std::ofstream(dir.file("q.tsv")) << header << good << "0.1\t0\t0\t0\t" << junk << "\t0\t0\t0\n";
    const std::string msg = test::error_message([&] { read_reference_tsv(dir.file("q.tsv")); });
    EXPECT_NE(msg.find("line 3, column A0_qw"), std::string::npos) << junk << ": " << msg;
  }
  std::ofstream(dir.file("norm.tsv")) << header << good << "0.1\t0\t0\t0\t2\t0\t0\t0\n";
  EXPECT_NE(test::error_message([&] {
              read_reference_tsv(dir.file("norm.tsv"));
            }).find("line 3: A0_qw.._qz have norm 2.000000, not a unit quaternion"),
            std::string::npos);
  std::ofstream(dir.file("part.tsv")) << "time_s\tA0_x\tA0_y\tA0_z\tA0_qw\tA0_qx\n"
                                      << "0\t0\t0\t0\t1\t0\n";
  EXPECT_NE(test::error_message([&] { read_reference_tsv(dir.file("part.tsv")); }).find("no A0_qy"),
            std::string::npos);
  // A valid file: orientations come back (w, x, y, z order), n/a as NaN.
  const double h = std::sqrt(0.5);
  std::ofstream(dir.file("ok.tsv")) << header << good << "0.1\t0\t0\t0\t" << h << "\t0\t0\t" << h
                                    << "\n0.2\t0\t0\t0\tn/a\tn/a\tn/a\tn/a\n";
  const ReferenceTrack t = read_reference_tsv(dir.file("ok.tsv"));
  ASSERT_EQ(t.orientations.size(), 1u);
  ASSERT_EQ(t.orientations[0].size(), 3u);
  EXPECT_NEAR(t.orientations[0][1].w(), h, 1e-6);
  EXPECT_NEAR(t.orientations[0][1].z(), h, 1e-6);
  EXPECT_TRUE(std::isnan(t.orientations[0][2].w()));
}

}  // namespace
}  // namespace metrack::io
