#pragma once
// A session's data quality, counted frame by frame from each pair's reason
// code (the session's /frames/reason; 0 = valid, core/pipeline.h
// InvalidReason): the Review workspace's session panel and the clinician
// report count it the same way. Core: plain values, no file I/O.
//
//  - valid: the frames in which a pair's estimate is valid, per pair;
//  - dropped frames: frames in which every pair reads "NaN or Inf input".
//    A session stores no overrun count: the engine writes each frame it
//    dropped (no free slot) as such a row (io/engine Engine::write_gap), and
//    an input that is NaN on every channel is equally a frame without samples;
//  - coil alarms: stretches of consecutive frames in which any pair reads
//    "coil silent" (a coil current below the pipeline's minimum), one alarm
//    each, and the number of such frames.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/pipeline.h"

namespace metrack::review {

class FrameQualityCounter {
 public:
  explicit FrameQualityCounter(std::size_t pairs) : valid_(pairs, 0) {}

  // One frame: `reason[p]` of every pair p, e.g. a SessionWindow's reason[p][f].
  template <typename ReasonOfPair>
  void add(ReasonOfPair&& reason) {
    const std::size_t pairs = valid_.size();
    bool all_non_finite = pairs > 0, any_silent = false;
    for (std::size_t p = 0; p < pairs; ++p) {
      const std::uint8_t code = reason(p);
      valid_[p] += code == 0 ? 1 : 0;
      all_non_finite = all_non_finite && code == kNonFinite;
      any_silent = any_silent || code == kCoilSilent;
    }
    ++frames_;
    dropped_frames_ += all_non_finite ? 1 : 0;
    coil_silent_frames_ += any_silent ? 1 : 0;
    if (any_silent && !in_alarm_) ++coil_alarms_;
    in_alarm_ = any_silent;
  }

  std::int64_t frames() const { return frames_; }
  const std::vector<std::int64_t>& valid_frames() const { return valid_; }
  std::int64_t dropped_frames() const { return dropped_frames_; }
  std::int64_t coil_silent_frames() const { return coil_silent_frames_; }
  int coil_alarms() const { return coil_alarms_; }
  // Valid estimates of every pair over every frame, in percent (0 without frames).
  double valid_percent_all() const {
    std::int64_t all = 0;
    for (const std::int64_t v : valid_) all += v;
    const double n = static_cast<double>(frames_) * static_cast<double>(valid_.size());
    return n > 0 ? 100.0 * static_cast<double>(all) / n : 0.0;
  }

 private:
  static constexpr auto kNonFinite = static_cast<std::uint8_t>(InvalidReason::kNonFinite);
  static constexpr auto kCoilSilent = static_cast<std::uint8_t>(InvalidReason::kCoilSilent);
  std::vector<std::int64_t> valid_;
  std::int64_t frames_ = 0, dropped_frames_ = 0, coil_silent_frames_ = 0;
  int coil_alarms_ = 0;
  bool in_alarm_ = false;
};

}  // namespace metrack::review
