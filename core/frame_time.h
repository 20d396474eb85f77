#pragma once
// The time base of every estimate (DESIGN 2, step 5): an estimate's time is
// the mean sample time of its window, (end - (L + 1) / 2) / fs seconds after
// the first sample of the recording, where `end` is one past the window's last
// sample. Frame k of a recording (k = 0, 1, ...) ends at (k + 1) x frame_size.
// The one formula the pipeline, the engine and the replays use.
#include <cmath>
#include <cstdint>

#include "core/rig.h"
#include "core/units.h"

namespace metrack {

constexpr double window_time_s(SampleIndex end, int window_length, double sample_rate_hz) {
  return (static_cast<double>(end) - (window_length + 1) / 2.0) / sample_rate_hz;
}

inline double frame_time_s(std::int64_t frame, const Rig& rig) {
  return window_time_s((frame + 1) * rig.frame_size, rig.matched_filter_length, rig.sample_rate_hz);
}

// The frame whose time is nearest `time_s` (the inverse of frame_time_s).
inline std::int64_t frame_at_time(double time_s, const Rig& rig) {
  const double k =
      (time_s * rig.sample_rate_hz + 0.5 * (rig.matched_filter_length + 1)) / rig.frame_size - 1.0;
  return static_cast<std::int64_t>(std::llround(k));
}

}  // namespace metrack
