#pragma once
// The time base of every estimate (docs/dev/architecture.md#time-base): an estimate's time is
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

// Seeking (a replay from part-way into a recording, `process --from`): the
// sample to start reading at so that the frames from `time_s` on equal those
// of a run from sample 0. It lies on the frame grid (frame ends stay
// (k + 1) x frame_size) and at least kSeekPrerollS before the first window
// that ends after `time_s` begins: the 40 ms window has filled by then and the
// equalizer's start-up transient has decayed (its poles are the sensor
// model's zeros, hundreds of hertz wide: they die out within milliseconds,
// and the pipeline trusts 10 ms after a bad sample; 0.25 s is a wide margin).
inline constexpr double kSeekPrerollS = 0.25;
inline SampleIndex seek_start_sample(double time_s, const Rig& rig) {
  if (!(time_s > 0.0)) return 0;
  const double window_start_s = time_s - 0.5 * rig.matched_filter_length / rig.sample_rate_hz;
  const double start = (window_start_s - kSeekPrerollS) * rig.sample_rate_hz;
  if (start <= 0.0) return 0;
  return static_cast<SampleIndex>(std::floor(start / rig.frame_size)) * rig.frame_size;
}

}  // namespace metrack
