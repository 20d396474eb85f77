#include "core/estimator/field_smoother.h"

#include <cmath>
#include <numbers>
#include <string>

#include "core/error.h"

namespace metrack::estimator {

std::vector<double> lowpass_taps(double cutoff_hz, double frame_rate_hz, int half_taps) {
  if (!(cutoff_hz > 0.0 && cutoff_hz < 0.5 * frame_rate_hz) || half_taps < 1)
    throw Error("field smoother: cutoff " + std::to_string(cutoff_hz) +
                " Hz must lie in (0, frame rate / 2), with at least one tap either side");
  const double pi = std::numbers::pi;
  const double wc = 2.0 * pi * cutoff_hz / frame_rate_hz;  // rad per frame
  const int n = 2 * half_taps + 1;
  std::vector<double> taps(static_cast<std::size_t>(n));
  double sum = 0.0;
  for (int k = -half_taps; k <= half_taps; ++k) {
    const double sinc = k == 0 ? wc / pi : std::sin(wc * k) / (pi * k);
    const double hamming = 0.54 + 0.46 * std::cos(pi * k / half_taps);
    taps[static_cast<std::size_t>(k + half_taps)] = sinc * hamming;
    sum += sinc * hamming;
  }
  for (double& t : taps) t /= sum;
  return taps;
}

double taps_gain(const std::vector<double>& taps, double f_hz, double frame_rate_hz) {
  const int half = static_cast<int>(taps.size() / 2);
  double g = 0.0;  // symmetric: the response is real, cos terms only
  for (int k = -half; k <= half; ++k)
    g += taps[static_cast<std::size_t>(k + half)] *
         std::cos(2.0 * std::numbers::pi * f_hz / frame_rate_hz * k);
  return std::abs(g);
}

FieldSmoother::FieldSmoother(const FieldSmootherOptions& o)
    : taps_(lowpass_taps(o.cutoff_hz, o.frame_rate_hz, o.half_taps)),
      half_(o.half_taps),
      ring_(taps_.size()),
      valid_(taps_.size(), 0) {}

void FieldSmoother::push(const PairRatios& ratio, bool valid, const Output& out) {
  const std::size_t slot =
      static_cast<std::size_t>(pushed_ % static_cast<std::int64_t>(ring_.size()));
  ring_[slot] = ratio;
  valid_[slot] = valid ? 1 : 0;
  ++pushed_;
  if (pushed_ > half_) emit(pushed_ - 1 - half_, out);
}

void FieldSmoother::finish(const Output& out) {
  for (std::int64_t c = std::max<std::int64_t>(0, pushed_ - half_); c < pushed_; ++c) emit(c, out);
}

void FieldSmoother::emit(std::int64_t centre, const Output& out) {
  const auto size = static_cast<std::int64_t>(ring_.size());
  const std::size_t cslot = static_cast<std::size_t>(centre % size);
  PairRatios sum{};
  if (!valid_[cslot]) {
    out(centre, sum, false);
    return;
  }
  double weight = 0.0;
  for (int k = -half_; k <= half_; ++k) {
    const std::int64_t f = centre + k;
    if (f < 0 || f >= pushed_) continue;  // before the start, not yet pushed (finish)
    const std::size_t slot = static_cast<std::size_t>(f % size);
    if (!valid_[slot]) continue;
    const double w = taps_[static_cast<std::size_t>(k + half_)];
    for (std::size_t e = 0; e < sum.size(); ++e) sum[e] += w * ring_[slot][e];
    weight += w;
  }
  for (auto& v : sum) v /= weight;
  out(centre, sum, true);
}

}  // namespace metrack::estimator
