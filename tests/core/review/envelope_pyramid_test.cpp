// The overview's min/max pyramid against a brute-force min/max of the same
// samples, column by column.
#include "core/review/envelope_pyramid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace {

using metrack::review::EnvelopePyramid;

// Brute force: min/max of the samples in [from, to) that are finite.
std::pair<double, double> brute(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double lo = NAN, hi = NAN;
  for (std::size_t i = from; i < to && i < v.size(); ++i) {
    if (!std::isfinite(v[i])) continue;
    lo = std::isnan(lo) ? v[i] : std::min(lo, v[i]);
    hi = std::isnan(hi) ? v[i] : std::max(hi, v[i]);
  }
  return {lo, hi};
}

TEST(EnvelopePyramid, ColumnsAtBlockBoundariesAreTheExactMinAndMax) {
  // A chirp with NaN gaps, appended in uneven chunks.
  std::vector<double> v(100000);
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = std::sin(1e-7 * static_cast<double>(i * i)) + 0.001 * static_cast<double>(i % 7);
  for (std::size_t i = 5000; i < 5300; ++i) v[i] = NAN;
  EnvelopePyramid p(32);
  for (std::size_t at = 0; at < v.size();) {
    const std::size_t n = std::min<std::size_t>(v.size() - at, 1 + (at * 7919) % 5000);
    p.append(std::span<const double>(v.data() + at, n));
    at += n;
  }
  EXPECT_EQ(p.size(), v.size());
  // 97,280 samples in 95 columns of 1024: every column is 32 whole level-5 blocks.
  const auto e = p.envelope(1024, 95 * 1024, 95);
  ASSERT_EQ(e.min.size(), 95u);
  EXPECT_EQ(e.samples_per_block, 1024u);
  for (std::size_t c = 0; c < 95; ++c) {
    const auto [lo, hi] = brute(v, 1024 + 1024 * c, 1024 + 1024 * (c + 1));
    EXPECT_EQ(e.min[c], lo) << c;
    EXPECT_EQ(e.max[c], hi) << c;
  }
}

TEST(EnvelopePyramid, AnyColumnContainsItsSamplesAndStaysWithinOneBlockOfThem) {
  std::vector<double> v(54321);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::cos(0.003 * static_cast<double>(i));
  EnvelopePyramid p(16);
  p.append(v);
  const std::size_t first = 777, count = 50000, columns = 313;
  const auto e = p.envelope(first, count, columns);
  ASSERT_EQ(e.min.size(), columns);
  const double per = static_cast<double>(count) / columns;
  for (std::size_t c = 0; c < columns; ++c) {
    const auto from = first + static_cast<std::size_t>(per * c);
    const auto to = first + static_cast<std::size_t>(per * (c + 1));
    const auto [lo, hi] = brute(v, from, to);
    // Never narrower than the samples themselves ...
    EXPECT_LE(e.min[c], lo);
    EXPECT_GE(e.max[c], hi);
    // ... and never wider than the blocks the column touches.
    const std::size_t b = e.samples_per_block;
    const auto [wlo, whi] = brute(v, from / b * b, (to + b - 1) / b * b);
    EXPECT_GE(e.min[c], wlo);
    EXPECT_LE(e.max[c], whi);
  }
}

TEST(EnvelopePyramid, TheLastColumnIncludesTheIncompleteTail) {
  // 1000 samples: 31 whole blocks of 32 and 8 in the block being filled; the
  // maximum sits in those last 8.
  std::vector<double> v(1000, 0.0);
  v[997] = 5.0;
  v[10] = -1.0;
  EnvelopePyramid p(32);
  p.append(v);
  const auto e = p.envelope(0, 1000, 4);
  ASSERT_EQ(e.max.size(), 4u);
  EXPECT_EQ(e.max[3], 5.0);
  EXPECT_EQ(e.min[0], -1.0);
  EXPECT_EQ(e.max[2], 0.0);
}

TEST(EnvelopePyramid, AllNanColumnsStayEmptyAndFineZoomAsksForTheSamples) {
  std::vector<double> v(4096, NAN);
  for (std::size_t i = 2048; i < 4096; ++i) v[i] = 1.0;
  EnvelopePyramid p(32);
  p.append(v);
  const auto e = p.envelope(0, 4096, 4);
  ASSERT_EQ(e.min.size(), 4u);
  EXPECT_TRUE(std::isnan(e.min[0]) && std::isnan(e.max[1]));
  EXPECT_EQ(e.min[2], 1.0);
  EXPECT_EQ(e.max[3], 1.0);
  // 10 samples per column: below a block, the pyramid has nothing to offer.
  EXPECT_TRUE(p.envelope(0, 1000, 100).min.empty());
  EXPECT_TRUE(EnvelopePyramid().envelope(0, 10, 1).min.empty());
}

}  // namespace
