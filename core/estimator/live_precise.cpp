#include "core/estimator/live_precise.h"

namespace metrack::estimator {

FieldSmootherOptions live_smoothing(double frame_rate_hz) {
  FieldSmootherOptions o;
  o.frame_rate_hz = frame_rate_hz;
  o.cutoff_hz = 12.0;
  o.half_taps = 5;
  o.kaiser_beta = 0.0;
  return o;
}

LivePrecise::LivePrecise(int pair_count, const FieldSmootherOptions& o)
    : taps_(lowpass_taps(o.cutoff_hz, o.frame_rate_hz, o.half_taps, o.kaiser_beta)),
      half_(o.half_taps),
      pairs_(pair_count),
      ring_(taps_.size() * static_cast<std::size_t>(pair_count)),
      valid_(taps_.size() * static_cast<std::size_t>(pair_count), 0) {}

void LivePrecise::push(const FrameResult& r) {
  const std::size_t base =
      static_cast<std::size_t>(pushed_ % static_cast<std::int64_t>(taps_.size())) *
      static_cast<std::size_t>(pairs_);
  for (int p = 0; p < pairs_; ++p) {
    const PairResult& pr = r.pairs[static_cast<std::size_t>(p)];
    valid_[base + static_cast<std::size_t>(p)] = pr.valid ? 1 : 0;
    if (pr.valid) ring_[base + static_cast<std::size_t>(p)] = pr.ratio_fit;
  }
  ++pushed_;
}

void LivePrecise::push_gap() {
  const std::size_t base =
      static_cast<std::size_t>(pushed_ % static_cast<std::int64_t>(taps_.size())) *
      static_cast<std::size_t>(pairs_);
  for (int p = 0; p < pairs_; ++p) valid_[base + static_cast<std::size_t>(p)] = 0;
  ++pushed_;
}

bool LivePrecise::smoothed(int pair, PairRatios& z) const {
  const std::int64_t c = centre();
  if (c < 0) return false;
  const auto n = static_cast<std::int64_t>(taps_.size());
  const auto at = [&](std::int64_t frame) {
    return static_cast<std::size_t>(frame % n) * static_cast<std::size_t>(pairs_) +
           static_cast<std::size_t>(pair);
  };
  if (!valid_[at(c)]) return false;
  PairRatios sum{};
  double weight = 0.0;
  for (std::int64_t k = -half_; k <= half_; ++k) {
    const std::int64_t frame = c + k;
    if (frame < 0 || !valid_[at(frame)]) continue;  // before the start; n/a or past the end
    const double w = taps_[static_cast<std::size_t>(k + half_)];
    for (std::size_t e = 0; e < sum.size(); ++e) sum[e] += w * ring_[at(frame)][e];
    weight += w;
  }
  for (auto& v : sum) v /= weight;  // > 0: the centre itself is valid
  z = sum;
  return true;
}

void LivePrecise::apply(const FramePipeline& pipeline, FrameResult& r) const {
  for (int p = 0; p < pairs_; ++p) {
    PairResult& pr = r.pairs[static_cast<std::size_t>(p)];
    PairRatios z;
    if (pr.valid && smoothed(p, z)) pipeline.evaluate_ratios(p, z, pr);
  }
}

}  // namespace metrack::estimator
