#pragma once
// Min/max envelopes of a long series at every zoom (the zoomed-out views of
// Sonic Visualiser and PlotJuggler): the review's overview of a session draws
// an hour of frames in a few hundred pixel columns without touching the frames
// again. Level 0 holds the min and max of each block of `base_block` samples;
// level k + 1 the min and max of two blocks of level k. Built once, streaming
// (append in any chunk sizes); memory is about 4 / base_block doubles per
// sample.
//
// NaN (an n/a estimate) is skipped; a block without a finite value is NaN in
// both min and max, and a column drawn from such blocks alone stays empty.
#include <cstddef>
#include <span>
#include <vector>

namespace metrack::review {

class EnvelopePyramid {
 public:
  explicit EnvelopePyramid(std::size_t base_block = 32);

  void append(std::span<const double> values);
  std::size_t size() const { return count_; }  // samples appended
  std::size_t levels() const { return min_.size(); }
  std::size_t base_block() const { return base_; }

  struct Envelope {
    std::vector<double> min, max;       // per column; NaN where a column has no finite value
    std::size_t samples_per_block = 1;  // of the level the columns were drawn from
  };
  // Samples [first, first + count) as `columns` columns, each the min and max
  // of the samples it spans, from the coarsest level whose blocks are no
  // longer than a column (exact at block boundaries; a column's edges are
  // rounded out to whole blocks of that level; the series' last, incomplete
  // blocks come from the finer levels). With fewer samples per column
  // than base_block the caller reads the samples themselves instead (returns
  // an empty envelope: there is nothing to gain from the pyramid there).
  Envelope envelope(std::size_t first, std::size_t count, std::size_t columns) const;

 private:
  void push_block(std::size_t level, double lo, double hi);

  std::size_t base_;
  std::size_t count_ = 0;
  // The block being filled at level 0.
  std::size_t partial_n_ = 0;
  double partial_lo_, partial_hi_;
  std::vector<std::vector<double>> min_, max_;  // [level][block]
  // A level's unpaired last block waits for its partner in pending_.
  std::vector<bool> has_pending_;
  std::vector<double> pending_lo_, pending_hi_;
};

}  // namespace metrack::review
