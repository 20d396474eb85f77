#include "core/estimator/field_smoother.h"

#include <cmath>
#include <numbers>
#include <string>

#include "core/error.h"

namespace metrack::estimator {

std::vector<double> lowpass_taps(double cutoff_hz, double frame_rate_hz, int half_taps,
                                 double kaiser_beta) {
  if (!(cutoff_hz > 0.0 && cutoff_hz < 0.5 * frame_rate_hz) || half_taps < 1 ||
      !(kaiser_beta >= 0.0))
    throw Error("field smoother: cutoff " + std::to_string(cutoff_hz) +
                " Hz must lie in (0, frame rate / 2), with at least one tap either side");
  const double pi = std::numbers::pi;
  const double wc = 2.0 * pi * cutoff_hz / frame_rate_hz;  // rad per frame
  const int n = 2 * half_taps + 1;
  std::vector<double> taps(static_cast<std::size_t>(n));
  const double i0_beta = std::cyl_bessel_i(0.0, kaiser_beta);
  double sum = 0.0;
  for (int k = -half_taps; k <= half_taps; ++k) {
    const double sinc = k == 0 ? wc / pi : std::sin(wc * k) / (pi * k);
    const double x = static_cast<double>(k) / half_taps;
    const double kaiser = std::cyl_bessel_i(0.0, kaiser_beta * std::sqrt(1.0 - x * x)) / i0_beta;
    taps[static_cast<std::size_t>(k + half_taps)] = sinc * kaiser;
    sum += sinc * kaiser;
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

const char* estimator_name(Estimator e) {
  return e == Estimator::kPrecise ? "precise" : "paper";
}

Estimator parse_estimator(const std::string& text, const std::string& what) {
  if (text == "paper") return Estimator::kPaper;
  if (text == "precise") return Estimator::kPrecise;
  throw Error(what + " " + text + ": must be paper or precise");
}

FieldSmootherOptions offline_smoothing(double frame_rate_hz) {
  FieldSmootherOptions o;
  o.frame_rate_hz = frame_rate_hz;
  return o;
}

FieldSmoother::FieldSmoother(const FieldSmootherOptions& o)
    : taps_(lowpass_taps(o.cutoff_hz, o.frame_rate_hz, o.half_taps, o.kaiser_beta)),
      half_(o.half_taps),
      ring_(taps_.size()),
      valid_(taps_.size(), 0) {}

void FieldSmoother::push(const PairRatios& ratio, bool valid, const Output& out) {
  const std::size_t slot =
      static_cast<std::size_t>(pushed_ % static_cast<std::int64_t>(ring_.size()));
  ring_[slot] = ratio;
  valid_[slot] = valid ? 1 : 0;
  ++pushed_;
  if (pushed_ > half_) emit_frame(pushed_ - 1 - half_, out);
}

void FieldSmoother::finish(const Output& out) {
  for (std::int64_t c = std::max<std::int64_t>(0, pushed_ - half_); c < pushed_; ++c)
    emit_frame(c, out);
}

void FieldSmoother::emit_frame(std::int64_t centre, const Output& out) {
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

std::vector<PairRatios> smooth_series(const std::vector<PairRatios>& z,
                                      const std::vector<std::uint8_t>& valid,
                                      const FieldSmootherOptions& options) {
  if (z.size() != valid.size())
    throw Error("field smoother: " + std::to_string(z.size()) + " ratios but " +
                std::to_string(valid.size()) + " validity flags");
  std::vector<PairRatios> out(z.size());
  FieldSmoother smoother(options);
  const auto keep = [&](std::int64_t f, const PairRatios& s, bool ok) {
    out[static_cast<std::size_t>(f)] = ok ? s : z[static_cast<std::size_t>(f)];
  };
  for (std::size_t n = 0; n < z.size(); ++n) smoother.push(z[n], valid[n] != 0, keep);
  smoother.finish(keep);
  return out;
}

}  // namespace metrack::estimator
