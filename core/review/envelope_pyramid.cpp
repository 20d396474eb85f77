#include "core/review/envelope_pyramid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace metrack::review {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// min/max that skip NaN (fmin/fmax return the other argument for one NaN).
double lo_of(double a, double b) {
  return std::fmin(a, b);
}
double hi_of(double a, double b) {
  return std::fmax(a, b);
}
}  // namespace

EnvelopePyramid::EnvelopePyramid(std::size_t base_block)
    : base_(std::max<std::size_t>(1, base_block)), partial_lo_(kNaN), partial_hi_(kNaN) {}

void EnvelopePyramid::push_block(std::size_t level, double lo, double hi) {
  while (true) {
    if (min_.size() <= level) {
      min_.emplace_back();
      max_.emplace_back();
      has_pending_.push_back(false);
      pending_lo_.push_back(kNaN);
      pending_hi_.push_back(kNaN);
    }
    min_[level].push_back(lo);
    max_[level].push_back(hi);
    if (!has_pending_[level]) {
      has_pending_[level] = true;
      pending_lo_[level] = lo;
      pending_hi_[level] = hi;
      return;
    }
    // Two blocks of this level make one of the next.
    has_pending_[level] = false;
    lo = lo_of(pending_lo_[level], lo);
    hi = hi_of(pending_hi_[level], hi);
    ++level;
  }
}

void EnvelopePyramid::append(std::span<const double> values) {
  for (const double v : values) {
    partial_lo_ = lo_of(partial_lo_, v);
    partial_hi_ = hi_of(partial_hi_, v);
    if (++partial_n_ == base_) {
      push_block(0, partial_lo_, partial_hi_);
      partial_n_ = 0;
      partial_lo_ = partial_hi_ = kNaN;
    }
  }
  count_ += values.size();
}

EnvelopePyramid::Envelope EnvelopePyramid::envelope(std::size_t first, std::size_t count,
                                                    std::size_t columns) const {
  Envelope out;
  if (columns == 0 || count == 0 || first >= count_ || min_.empty()) return out;
  count = std::min(count, count_ - first);
  const double per_column = static_cast<double>(count) / static_cast<double>(columns);
  if (per_column < static_cast<double>(base_)) return out;
  // The coarsest level whose block fits in a column.
  std::size_t level = 0;
  std::size_t block = base_;
  while (level + 1 < min_.size() && static_cast<double>(2 * block) <= per_column) {
    ++level;
    block *= 2;
  }
  out.samples_per_block = block;
  out.min.assign(columns, kNaN);
  out.max.assign(columns, kNaN);
  const auto& lo = min_[level];
  const auto& hi = max_[level];
  for (std::size_t c = 0; c < columns; ++c) {
    const std::size_t from = first + static_cast<std::size_t>(per_column * static_cast<double>(c));
    const std::size_t to =
        first + static_cast<std::size_t>(per_column * static_cast<double>(c + 1));
    // Whole blocks of this level that the column touches.
    const std::size_t end = std::max(to, from + 1);
    const std::size_t b0 = from / block;
    const std::size_t b1 = std::min(lo.size(), (end + block - 1) / block);
    for (std::size_t b = b0; b < b1; ++b) {
      out.min[c] = lo_of(out.min[c], lo[b]);
      out.max[c] = hi_of(out.max[c], hi[b]);
    }
    // The series' tail that this level has no whole block for yet: the finer
    // levels' last blocks, then the block being filled at level 0.
    std::size_t covered = lo.size() * block;
    for (std::size_t l = level; l-- > 0 && end > covered;) {
      const std::size_t bl = base_ << l;
      const std::size_t first_block = std::max(covered, from) / bl;
      const std::size_t last_block = std::min(min_[l].size(), (end + bl - 1) / bl);
      for (std::size_t b = first_block; b < last_block; ++b) {
        out.min[c] = lo_of(out.min[c], min_[l][b]);
        out.max[c] = hi_of(out.max[c], max_[l][b]);
      }
      covered = std::max(covered, min_[l].size() * bl);
    }
    if (end > covered && partial_n_ > 0) {
      out.min[c] = lo_of(out.min[c], partial_lo_);
      out.max[c] = hi_of(out.max[c], partial_hi_);
    }
  }
  return out;
}

}  // namespace metrack::review
