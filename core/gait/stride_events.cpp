#include "core/gait/stride_events.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace metrack::gait {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + mid));
  return m;
}

// Normalized autocorrelation at `lag` over the pairs of valid samples.
double correlation_at(std::span<const double> x, std::size_t lag) {
  double sxy = 0, sxx = 0, syy = 0;
  const std::size_t n = x.size();
  for (std::size_t i = 0; i + lag < n; ++i) {
    const double a = x[i], b = x[i + lag];
    if (std::isnan(a) || std::isnan(b)) continue;
    sxy += a * b;
    sxx += a * a;
    syy += b * b;
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

}  // namespace

double sample_interval_s(std::span<const double> time_s) {
  if (time_s.size() < 2) return 0.0;
  std::vector<double> d;
  // A sample of the differences is enough for the median of a uniform grid.
  const std::size_t step = std::max<std::size_t>(1, time_s.size() / 4096);
  for (std::size_t i = 0; i + 1 < time_s.size(); i += step) d.push_back(time_s[i + 1] - time_s[i]);
  const double m = median(std::move(d));
  return m > 0 ? m : 0.0;
}

std::vector<double> moving_average(std::span<const double> x, std::size_t window) {
  const std::size_t n = x.size();
  std::vector<double> out(n, kNaN);
  if (window < 1) window = 1;
  const std::size_t half = window / 2;
  // Running sums of values and of valid counts: O(n) for any window.
  std::vector<double> sum(n + 1, 0.0);
  std::vector<std::size_t> count(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const bool ok = !std::isnan(x[i]);
    sum[i + 1] = sum[i] + (ok ? x[i] : 0.0);
    count[i + 1] = count[i] + (ok ? 1 : 0);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= half ? i - half : 0;
    const std::size_t hi = std::min(n, i + half + 1);
    const std::size_t c = count[hi] - count[lo];
    if (std::isnan(x[i]) || c == 0) continue;
    out[i] = (sum[hi] - sum[lo]) / static_cast<double>(c);
  }
  return out;
}

std::vector<double> bridge_short_gaps(std::span<const double> x, std::size_t max_run) {
  std::vector<double> out(x.begin(), x.end());
  const std::size_t n = out.size();
  std::size_t i = 0;
  while (i < n) {
    if (!std::isnan(out[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && std::isnan(out[j])) ++j;
    if (i > 0 && j < n && j - i <= max_run) {
      const double a = out[i - 1], b = out[j];
      const double len = static_cast<double>(j - i + 1);
      for (std::size_t k = i; k < j; ++k)
        out[k] = a + (b - a) * static_cast<double>(k - i + 1) / len;
    }
    i = j;
  }
  return out;
}

PeriodEstimate estimate_period(std::span<const double> x, double dt_s,
                               const StrideEventOptions& options) {
  PeriodEstimate est;
  if (dt_s <= 0 || x.empty()) return est;
  const std::size_t k_min = static_cast<std::size_t>(std::ceil(options.min_stride_s / dt_s));
  const std::size_t k_max = static_cast<std::size_t>(std::floor(options.max_stride_s / dt_s));
  // At least two periods of the longest stride, or the correlation at long
  // lags rests on too few pairs.
  if (k_max <= k_min + 2 || x.size() < 2 * k_max) return est;
  double mean = 0;
  std::size_t valid = 0;
  for (double v : x)
    if (!std::isnan(v)) mean += v, ++valid;
  if (valid < k_max) return est;
  mean /= static_cast<double>(valid);
  std::vector<double> centred(x.begin(), x.end());
  for (double& v : centred) v -= mean;

  // One lag beyond each end, so that a peak at either bound is not taken for
  // a maximum.
  const std::size_t lo = k_min - 1, hi = k_max + 1;
  std::vector<double> r(hi + 2, 0.0);
  for (std::size_t k = lo; k <= hi + 1; ++k) r[k] = correlation_at(centred, k);
  std::vector<std::size_t> peaks;
  for (std::size_t k = k_min; k <= k_max; ++k)
    if (r[k] > r[k - 1] && r[k] >= r[k + 1]) peaks.push_back(k);
  if (peaks.empty()) return est;
  std::size_t best = *std::max_element(peaks.begin(), peaks.end(),
                                       [&](std::size_t a, std::size_t b) { return r[a] < r[b]; });
  // A periodic signal correlates as well at two or three periods as at one
  // (less the cadence's drift): take the shortest lag whose peak comes close
  // to the best one's, which is the period and not a multiple of it.
  for (std::size_t p : peaks) {
    if (p >= best) break;
    const double ratio = static_cast<double>(best) / static_cast<double>(p);
    const double nearest = std::round(ratio);
    if (nearest >= 2 && std::abs(ratio - nearest) < 0.15 * nearest && r[p] >= 0.8 * r[best]) {
      best = p;
      break;
    }
  }
  if (r[best] < 0.3) return est;
  // Parabola through the peak and its neighbours: a fraction of a frame.
  const double y0 = r[best - 1], y1 = r[best], y2 = r[best + 1];
  const double den = y0 - 2 * y1 + y2;
  const double off = den < 0 ? std::clamp(0.5 * (y0 - y2) / den, -0.5, 0.5) : 0.0;
  est.period_s = (static_cast<double>(best) + off) * dt_s;
  est.correlation = y1;
  return est;
}

StrideEvents detect_stride_events(std::span<const double> time_s,
                                  std::span<const double> distance_m,
                                  const StrideEventOptions& options) {
  StrideEvents out;
  const std::size_t n = std::min(time_s.size(), distance_m.size());
  const double dt = sample_interval_s(time_s.first(n));
  if (n < 3 || dt <= 0) return out;

  std::size_t window = static_cast<std::size_t>(std::lround(options.smoothing_s / dt));
  window |= 1;  // odd: centred
  const auto max_run = static_cast<std::size_t>(options.max_bridged_gap_s / dt);
  const std::vector<double> y =
      moving_average(bridge_short_gaps(distance_m.first(n), max_run), window);

  // Blocks of about period_block_s, split evenly so that the last is not a stub.
  const double duration = time_s[n - 1] - time_s[0];
  const std::size_t blocks =
      std::max<std::size_t>(1, static_cast<std::size_t>(duration / options.period_block_s));
  std::vector<std::size_t> block_start(blocks + 1);
  for (std::size_t b = 0; b <= blocks; ++b) block_start[b] = n * b / blocks;
  std::vector<double> periods;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t a = block_start[b], e = block_start[b + 1];
    PeriodEstimate est = estimate_period(std::span(y).subspan(a, e - a), dt, options);
    est.start_s = time_s[a];
    est.end_s = time_s[e - 1];
    if (est.period_s > 0) periods.push_back(est.period_s);
    out.blocks.push_back(est);
  }
  if (periods.empty()) return out;
  out.period_s = median(periods);

  struct Candidate {
    std::size_t i;
    double prominence;
  };
  std::vector<Candidate> candidates;
  for (std::size_t b = 0; b < blocks; ++b) {
    const double period = out.blocks[b].period_s;
    if (period <= 0) continue;  // no gait in this block (standing, or all n/a)
    const auto h = static_cast<std::size_t>(options.search_half_width_periods * period / dt);
    const auto c = std::max<std::size_t>(
        1, static_cast<std::size_t>(options.clear_half_width_periods * period / dt));
    for (std::size_t i = std::max(block_start[b], c); i < block_start[b + 1] && i + c < n; ++i) {
      const double v = y[i];
      // Local minima only; ties go to the earliest sample, here and below, so
      // that a flat bottom of two equal samples gives one event, not none.
      if (std::isnan(v) || !(v < y[i - 1] && v <= y[i + 1])) continue;
      bool clear = true;
      for (std::size_t j = i - c; j <= i + c && clear; ++j) clear = !std::isnan(y[j]);
      if (!clear) continue;
      const std::size_t lo = i >= h ? i - h : 0, hi = std::min(n - 1, i + h);
      bool lowest = true;
      double top = v;
      for (std::size_t j = lo; j <= hi && lowest; ++j) {
        if (std::isnan(y[j])) continue;
        lowest = j < i ? y[j] > v : y[j] >= v;
        top = std::max(top, y[j]);
      }
      if (lowest) candidates.push_back({i, top - v});
    }
  }
  std::vector<double> prominences;
  for (const Candidate& cand : candidates) prominences.push_back(cand.prominence);
  const double typical = median(prominences);
  for (const Candidate& cand : candidates) {
    if (!(cand.prominence >= options.min_relative_prominence * typical) || cand.prominence <= 0)
      continue;
    const std::size_t i = cand.i;
    const double y0 = y[i - 1], y1 = y[i], y2 = y[i + 1];
    const double den = y0 - 2 * y1 + y2;
    const double off = den > 0 ? std::clamp(0.5 * (y0 - y2) / den, -0.5, 0.5) : 0.0;
    out.time_s.push_back(time_s[i] + off * 0.5 * (time_s[i + 1] - time_s[i - 1]));
  }
  return out;
}

}  // namespace metrack::gait
