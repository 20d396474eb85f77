#include "core/review/range_statistics.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace metrack::review {

FrameSpan frames_in_range(std::span<const double> time_s, double from_s, double to_s) {
  FrameSpan s;
  s.first = static_cast<std::size_t>(std::lower_bound(time_s.begin(), time_s.end(), from_s) -
                                     time_s.begin());
  s.last = static_cast<std::size_t>(std::upper_bound(time_s.begin(), time_s.end(), to_s) -
                                    time_s.begin());
  return s;
}

PairRangeStatistics pair_range_statistics(std::span<const double> distance_m,
                                          std::span<const std::uint8_t> reason,
                                          std::span<const double> reference_m,
                                          double max_distance_m) {
  if (reason.size() != distance_m.size() ||
      (!reference_m.empty() && reference_m.size() != distance_m.size()))
    throw Error("range statistics: " + std::to_string(distance_m.size()) + " distances, " +
                std::to_string(reason.size()) + " reasons and " +
                std::to_string(reference_m.size()) + " reference distances");
  PairRangeStatistics s;
  s.frames = static_cast<std::int64_t>(distance_m.size());
  for (const std::uint8_t code : reason) {
    s.frames_by_reason[code < kRangeReasonCodes ? code : kRangeReasonCodes] += 1;
    if (code == 0) ++s.valid_frames;
  }
  if (reference_m.empty()) return s;
  s.error = calibration::pair_error_stats(distance_m, reference_m, max_distance_m);
  // max |error| over the samples pair_error_stats counts.
  double m = -1.0;
  for (std::size_t i = 0; i < distance_m.size(); ++i)
    if (std::isfinite(distance_m[i]) && std::isfinite(reference_m[i]) &&
        reference_m[i] <= max_distance_m)
      m = std::max(m, std::abs(distance_m[i] - reference_m[i]));
  if (m >= 0.0) s.max_abs_error_m = m;
  return s;
}

}  // namespace metrack::review
