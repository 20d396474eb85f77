#include "io/review/session_overview.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace metrack::io {

namespace {
// Frames per window read while building: 32768 frames of 8 pairs are ~2 MB.
constexpr std::int64_t kBuildWindow = 32768;
}  // namespace

SessionOverview::SessionOverview(const std::string& path) : reader_(path) {
  const std::size_t pairs = static_cast<std::size_t>(reader_.layout().pairs());
  distance_.assign(pairs, review::EnvelopePyramid());
  reference_.assign(pairs, review::EnvelopePyramid());
  const std::int64_t n = reader_.frame_count();
  // The frame period from the layout: the time stamps are exact multiples of
  // it (core/frame_time.h).
  const auto& layout = reader_.layout();
  frame_period_s_ = layout.sample_rate_hz > 0 ? layout.frame_size / layout.sample_rate_hz : 0.0;
  quality_ = review::FrameQualityCounter(pairs);
  for (std::int64_t first = 0; first < n; first += kBuildWindow) {
    const SessionWindow w = reader_.read_frames(first, kBuildWindow);
    if (first == 0 && !w.time_s.empty()) first_time_s_ = w.time_s.front();
    if (!w.time_s.empty()) duration_s_ = w.time_s.back() - first_time_s_ + frame_period_s_;
    if (w.reason.size() != pairs || w.distance_m.size() != pairs ||
        w.reference_distance_m.size() != pairs)
      throw Error(path + ": the per-pair datasets do not match pair_names (a damaged session)");
    for (std::size_t f = 0; f < w.time_s.size(); ++f)
      quality_.add([&](std::size_t p) { return w.reason[p][f]; });
    for (std::size_t p = 0; p < pairs; ++p) {
      distance_[p].append(w.distance_m[p]);
      reference_[p].append(w.reference_distance_m[p]);
      if (!has_reference_)
        has_reference_ =
            std::any_of(w.reference_distance_m[p].begin(), w.reference_distance_m[p].end(),
                        [](double d) { return std::isfinite(d); });
    }
  }
  events_ = reader_.read_events();
}

std::int64_t SessionOverview::frame_at(double time_s) const {
  if (!(frame_period_s_ > 0.0)) return 0;
  const double k = std::ceil((time_s - first_time_s_) / frame_period_s_ - 1e-9);
  return std::clamp<std::int64_t>(static_cast<std::int64_t>(k), 0, frame_count());
}

review::EnvelopePyramid::Envelope SessionOverview::distance_envelope(std::size_t pair,
                                                                     std::int64_t first,
                                                                     std::int64_t count,
                                                                     std::size_t columns) const {
  if (pair >= distance_.size() || first < 0 || count <= 0) return {};
  return distance_[pair].envelope(static_cast<std::size_t>(first), static_cast<std::size_t>(count),
                                  columns);
}

review::EnvelopePyramid::Envelope SessionOverview::reference_envelope(std::size_t pair,
                                                                      std::int64_t first,
                                                                      std::int64_t count,
                                                                      std::size_t columns) const {
  if (pair >= reference_.size() || first < 0 || count <= 0) return {};
  return reference_[pair].envelope(static_cast<std::size_t>(first), static_cast<std::size_t>(count),
                                   columns);
}

}  // namespace metrack::io
