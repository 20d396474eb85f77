#pragma once
// The statistics of a selected range of a session, per pair, from the frames'
// values (the Review workspace's statistics table; docs/user/review-and-export.md).
// Core: plain values, no file I/O.
//
//  - frames_in_range: the frames with from_s <= time_s <= to_s of a window of
//    frames sorted by time (as the CSV export and the gait job select them);
//  - per pair: the frames, the valid ones (reason 0), the frames by reason
//    code (core/pipeline.h InvalidReason; codes from kRangeReasonCodes on
//    counted together as "other"), and against the reference, where there is
//    one, the error statistics of core/calibration/metrics.h
//    (pair_error_stats: both finite, truth <= max_distance_m) and the largest
//    |error| over the same samples.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "core/calibration/metrics.h"

namespace metrack::review {

// Reason codes counted one by one: 0 (valid) to kRangeReasonCodes - 1; the
// rest go to frames_by_reason[kRangeReasonCodes] ("other").
inline constexpr std::uint8_t kRangeReasonCodes = 6;

// Frames [first, last) of a time series sorted ascending.
struct FrameSpan {
  std::size_t first = 0, last = 0;
  std::size_t size() const { return last > first ? last - first : 0; }
};
FrameSpan frames_in_range(std::span<const double> time_s, double from_s, double to_s);

struct PairRangeStatistics {
  std::int64_t frames = 0;
  std::int64_t valid_frames = 0;
  // Index: reason code 0 .. kRangeReasonCodes - 1, then "other".
  std::vector<std::int64_t> frames_by_reason = std::vector<std::int64_t>(kRangeReasonCodes + 1, 0);
  // Count 0 and NaN without a reference, or with no sample in range.
  calibration::PairErrorStats error;
  double max_abs_error_m = std::numeric_limits<double>::quiet_NaN();
};

// One pair over a range: `distance_m` and `reason` of its frames, and
// `reference_m` of the same frames or empty (no reference). Throws
// metrack::Error if the lengths differ.
PairRangeStatistics pair_range_statistics(
    std::span<const double> distance_m, std::span<const std::uint8_t> reason,
    std::span<const double> reference_m,
    double max_distance_m = calibration::kDefaultMaxDistance_m);

}  // namespace metrack::review
