#pragma once
// The precise estimator live (docs/dev/architecture.md#the-precise-estimator): what `--estimator
// precise` does offline, within a delay a live view can take.
//
// Offline, each pair's slope-fit ratios are smoothed zero-phase over ±0.43 s
// (field_smoother.h). Live, the smoothing may look only a few frames ahead:
// a symmetric FIR of 2h + 1 taps at a fixed delay of h frames. With h = 5
// (53 ms at 93.75 Hz) no filter can both keep gait's harmonics (to ~5 Hz)
// and cut far below them: the taps are a sinc at 12 Hz (rectangular window),
// within 1 % of unit gain to 3 Hz and 4 % at 5 Hz, and they pass ~0.8 of the
// 40 ms window's noise amplitude (the offline filter ~0.6).
//
// Lifecycle: construct (allocates) -> per frame, in order, push() (a frame's
// result) or push_gap() (a frame with no result: dropped, or past the end of
// a run, to flush the last h) -> whenever centre() >= 0, apply() to the
// result of frame centre() (h frames back) rewrites its distances, field and
// pose from the smoothed ratios. Never allocates after construction.
// Core: no I/O, no threads.
#include <cstdint>
#include <vector>

#include "core/estimator/field_smoother.h"
#include "core/pipeline.h"

namespace metrack::estimator {

// The live smoothing at a rig's frame rate: 12 Hz, 5 frames either side
// (the delay), rectangular window.
FieldSmootherOptions live_smoothing(double frame_rate_hz);

class LivePrecise {
 public:
  LivePrecise(int pair_count, const FieldSmootherOptions& options);

  // Frame number pushed() gets `r`: each pair's ratio_fit where it is valid
  // (the pipeline must fit the amplitude slopes).
  void push(const FrameResult& r);
  // Frame number pushed() has no result.
  void push_gap();
  std::int64_t pushed() const { return pushed_; }
  // The frame whose smoothing is complete after the last push, or -1.
  std::int64_t centre() const { return pushed_ - 1 - half_; }
  // `r` is frame centre()'s result: every pair that is valid there gets the
  // precise values from its ratios smoothed over frames centre() +- h (the
  // taps renormalized over the valid ones); an n/a pair stays n/a.
  void apply(const FramePipeline& pipeline, FrameResult& r) const;
  // Pair `pair`'s smoothed ratios at frame centre(); false where that frame
  // is n/a for the pair (z untouched).
  bool smoothed(int pair, PairRatios& z) const;

  int delay_frames() const { return half_; }
  const std::vector<double>& taps() const { return taps_; }

 private:
  std::vector<double> taps_;
  int half_ = 0;
  int pairs_ = 0;
  std::vector<PairRatios> ring_;  // [frame % taps][pair]
  std::vector<std::uint8_t> valid_;
  std::int64_t pushed_ = 0;
};

}  // namespace metrack::estimator
