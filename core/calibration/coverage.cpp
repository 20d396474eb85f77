#include "core/calibration/coverage.h"

#include <cmath>
#include <cstdio>

namespace metrack::calibration {

PairCoverage::PairCoverage(const CoverageLimits& limits) : limits_(limits) {
  const double bins = std::ceil((limits_.high_m - limits_.low_m) / limits_.bin_m - 1e-9);
  bins_.assign(bins > 0 ? static_cast<std::size_t>(bins) : 0, 0);
}

void PairCoverage::add(double reference_m, bool valid) {
  ++samples_;
  if (!valid || !std::isfinite(reference_m) || reference_m <= 0.0 ||
      reference_m > limits_.max_distance_m)
    return;
  ++in_range_;
  if (!(reference_m >= min_m_)) min_m_ = reference_m;  // also replaces the initial NaN
  if (!(reference_m <= max_m_)) max_m_ = reference_m;
  // A bin's lower edge belongs to it: (0.15 - 0.10) / 0.05 is 0.99999... in
  // binary, hence the nudge of a billionth of a bin.
  const double at = std::floor((reference_m - limits_.low_m) / limits_.bin_m + 1e-9);
  if (at >= 0.0 && at < static_cast<double>(bins_.size())) ++bins_[static_cast<std::size_t>(at)];
}

void PairCoverage::clear() { *this = PairCoverage(limits_); }

double PairCoverage::span_m() const { return in_range_ ? max_m_ - min_m_ : 0.0; }

double PairCoverage::bin_low_m(std::size_t bin) const {
  return limits_.low_m + static_cast<double>(bin) * limits_.bin_m;
}

PairCoverage::Verdict PairCoverage::verdict() const {
  if (in_range_ < limits_.min_samples) return Verdict::kTooFew;
  if (span_m() < limits_.narrow_span_m) return Verdict::kNarrow;
  return Verdict::kOk;
}

std::string PairCoverage::message() const {
  char text[256];
  switch (verdict()) {
    case Verdict::kOk:
      return "";
    case Verdict::kTooFew:
      std::snprintf(text, sizeof text,
                    "%zu samples within %.0f cm, fewer than the %zu weights: this pair cannot be "
                    "trained",
                    in_range_, 100 * limits_.max_distance_m, limits_.min_samples);
      return text;
    case Verdict::kNarrow:
      std::snprintf(text, sizeof text,
                    "%zu samples cover only %.1f cm (%.1f-%.1f cm): a calibration trained on "
                    "them extrapolates poorly outside that range (add a wand recording)",
                    in_range_, 100 * span_m(), 100 * min_m_, 100 * max_m_);
      return text;
  }
  return "";
}

}  // namespace metrack::calibration
