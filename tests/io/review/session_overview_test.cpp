// The review's session overview against the session read whole: windows of
// frames equal the same rows of read_all(), the overview's envelopes contain
// exactly the min and max of the frames they span (brute force), and a bad
// file is refused by name.
#include "io/review/session_overview.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "tests/support/files.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"

namespace {

std::string record_session(const metrack::test::TempDir& dir, double seconds) {
  const std::string path = dir.file("s.h5");
  const auto r = metrack::test::record_sim_session({.path = path, .seconds = seconds});
  EXPECT_TRUE(r.closed_cleanly) << r.end_reason;
  return path;
}

TEST(SessionOverview, WindowsAndEnvelopesAgreeWithTheWholeSession) {
  const metrack::test::TempDir dir;
  const std::string path = record_session(dir, 60.0);
  const metrack::io::SessionOverview overview(path);
  const metrack::io::SessionData all = metrack::io::SessionReader(path).read_all();
  ASSERT_EQ(overview.frame_count(), all.frame_count());
  ASSERT_EQ(overview.frame_count(), 5625);  // 60 s x 93.75 frames/s
  EXPECT_TRUE(overview.has_reference());
  EXPECT_NEAR(overview.duration_s(), 60.0, 1e-9);
  EXPECT_EQ(overview.frame_at(all.time_s[1234]), 1234);
  EXPECT_EQ(overview.frame_at(-5.0), 0);
  EXPECT_EQ(overview.frame_at(1e9), overview.frame_count());

  // A window: the same values as the rows of read_all, clamped at the end.
  const auto w = overview.reader().read_frames(5000, 1000);
  EXPECT_EQ(w.first_frame, 5000);
  ASSERT_EQ(w.time_s.size(), 625u);
  for (std::size_t i = 0; i < w.time_s.size(); ++i) {
    EXPECT_EQ(w.time_s[i], all.time_s[5000 + i]);
    for (std::size_t p = 0; p < all.distance_m.size(); ++p) {
      const double a = all.distance_m[p][5000 + i], b = w.distance_m[p][i];
      EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b)));
      EXPECT_EQ(w.reason[p][i], all.reason[p][5000 + i]);
    }
  }
  EXPECT_TRUE(overview.reader().read_frames(9000, 10).time_s.empty());

  // The overview of the whole session in 100 columns contains, per column,
  // the frames it spans and nothing beyond the blocks it touches.
  for (std::size_t p = 0; p < all.distance_m.size(); ++p) {
    const auto e = overview.distance_envelope(p, 0, overview.frame_count(), 100);
    ASSERT_EQ(e.min.size(), 100u);
    const double per = static_cast<double>(overview.frame_count()) / 100.0;
    for (std::size_t c = 0; c < 100; ++c) {
      const auto from = static_cast<std::size_t>(per * c),
                 to = static_cast<std::size_t>(per * (c + 1));
      double lo = INFINITY, hi = -INFINITY;
      for (std::size_t f = from; f < to; ++f) {
        const double d = all.distance_m[p][f];
        if (std::isfinite(d)) lo = std::min(lo, d), hi = std::max(hi, d);
      }
      if (!std::isfinite(lo)) continue;  // a column of n/a frames only (the first window)
      EXPECT_LE(e.min[c], lo) << p << " " << c;
      EXPECT_GE(e.max[c], hi) << p << " " << c;
      const std::size_t b = e.samples_per_block;
      double wlo = INFINITY, whi = -INFINITY;
      for (std::size_t f = from / b * b;
           f < std::min(all.distance_m[p].size(), (to + b - 1) / b * b); ++f) {
        const double d = all.distance_m[p][f];
        if (std::isfinite(d)) wlo = std::min(wlo, d), whi = std::max(whi, d);
      }
      EXPECT_GE(e.min[c], wlo);
      EXPECT_LE(e.max[c], whi);
    }
  }
}

TEST(SessionOverview, ATruncatedOrForeignFileIsRefusedByName) {
  const metrack::test::TempDir dir;
  const std::string path = record_session(dir, 5.0);
  const std::string bytes = metrack::test::file_bytes(path);
  {
    std::ofstream cut(dir.file("cut.h5"), std::ios::binary);
    cut << bytes.substr(0, bytes.size() / 2);
  }
  std::ofstream(dir.file("foreign.h5")) << "not hdf5";
  for (const std::string& f : {dir.file("cut.h5"), dir.file("foreign.h5")}) {
    try {
      const metrack::io::SessionOverview o(f);
      ADD_FAILURE() << f << " opened";
    } catch (const metrack::Error& e) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  }
}

}  // namespace
