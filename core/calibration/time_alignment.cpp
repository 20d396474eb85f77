#include "core/calibration/time_alignment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/error.h"

namespace metrack::calibration {

namespace {

// Linear interpolation of s at t; NaN outside its span or next to a NaN.
// The search starts where a uniformly sampled series would have t (a
// motion-capture export is), so it costs a step or two per look-up.
double interpolate(const TimeSeries& s, double t) {
  const auto& ts = s.time_s;
  const std::size_t n = ts.size();
  if (n == 0 || t < ts.front() || t > ts.back()) return std::numeric_limits<double>::quiet_NaN();
  if (n == 1) return s.value[0];
  const double span = ts.back() - ts.front();
  std::size_t i = span > 0.0 ? static_cast<std::size_t>((t - ts.front()) / span * (n - 1)) : 0;
  i = std::min(i, n - 2);
  while (i > 0 && ts[i] > t) --i;
  while (i + 2 < n && ts[i + 1] <= t) ++i;
  const double w = (t - ts[i]) / (ts[i + 1] - ts[i]);
  return s.value[i] + w * (s.value[i + 1] - s.value[i]);
}

struct Sums {
  double n = 0, x = 0, y = 0, xx = 0, yy = 0, xy = 0, d2 = 0;
  void add(double a, double b) {
    n += 1;
    x += a;
    y += b;
    xx += a * a;
    yy += b * b;
    xy += a * b;
    d2 += (a - b) * (a - b);
  }
  double covariance() const { return xy / n - (x / n) * (y / n); }
  double variance_x() const { return xx / n - (x / n) * (x / n); }
  double variance_y() const { return yy / n - (y / n) * (y / n); }
};

// Pooled correlation: each pair's covariance and variances, summed, so that a
// pair with much motion weighs more than one that barely moves.
// stride > 1 uses every stride-th ME sample (the coarse search: its 10 ms
// steps need nothing like 93.75 samples a second).
double pooled(const std::vector<TimeSeries>& me, const std::vector<TimeSeries>& reference,
              double offset_s, std::size_t* samples, double* rms, std::size_t stride = 1) {
  double cov = 0.0, var_me = 0.0, var_ref = 0.0, d2 = 0.0, n_all = 0.0;
  for (std::size_t p = 0; p < me.size(); ++p) {
    Sums s;
    for (std::size_t k = 0; k < me[p].time_s.size(); k += stride) {
      const double a = me[p].value[k];
      if (!std::isfinite(a)) continue;
      const double b = interpolate(reference[p], me[p].time_s[k] - offset_s);
      if (!std::isfinite(b)) continue;
      s.add(a, b);
    }
    if (s.n < 2) continue;
    cov += s.n * s.covariance();
    var_me += s.n * s.variance_x();
    var_ref += s.n * s.variance_y();
    d2 += s.d2;
    n_all += s.n;
  }
  if (samples) *samples = static_cast<std::size_t>(n_all);
  if (rms) *rms = n_all > 0 ? std::sqrt(d2 / n_all) : std::numeric_limits<double>::quiet_NaN();
  if (!(var_me > 0.0) || !(var_ref > 0.0)) return -1.0;
  return cov / std::sqrt(var_me * var_ref);
}

constexpr std::size_t kCoarseStride = 4;

std::string mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f mm", 1e3 * m);
  return b;
}

}  // namespace

double alignment_correlation(const std::vector<TimeSeries>& me,
                             const std::vector<TimeSeries>& reference, double offset_s,
                             std::size_t* samples) {
  return pooled(me, reference, offset_s, samples, nullptr);
}

AlignmentResult align_reference(const std::vector<TimeSeries>& me,
                                const std::vector<TimeSeries>& reference,
                                const AlignmentOptions& o) {
  if (me.size() != reference.size() || me.empty())
    throw Error("time alignment: " + std::to_string(me.size()) + " ME pairs but " +
                std::to_string(reference.size()) + " reference pairs");
  AlignmentResult r;
  for (const TimeSeries& s : reference) {
    Sums sums;
    for (const double v : s.value)
      if (std::isfinite(v)) sums.add(v, v);
    if (sums.n > 1)
      r.reference_motion_m = std::max(r.reference_motion_m, std::sqrt(sums.variance_x()));
  }
  if (r.reference_motion_m < o.min_motion_m)
    throw Error("time alignment: too little motion to align (the reference distances vary by " +
                mm(r.reference_motion_m) + " at most, " + mm(o.min_motion_m) + " needed)");

  // Coarse: every step over the range.
  const int coarse = static_cast<int>(std::lround(o.search_range_s / o.coarse_step_s));
  std::vector<double> c(static_cast<std::size_t>(2 * coarse + 1));
  int best = -1;
  for (int i = -coarse; i <= coarse; ++i) {
    std::size_t n = 0;
    const double v = pooled(me, reference, i * o.coarse_step_s, &n, nullptr, kCoarseStride);
    c[static_cast<std::size_t>(i + coarse)] =
        kCoarseStride * n / me.size() >= o.min_overlap ? v : -1.0;
    if (best < 0 || c[static_cast<std::size_t>(i + coarse)] > c[static_cast<std::size_t>(best)])
      best = i + coarse;
  }
  if (c[static_cast<std::size_t>(best)] <= -1.0)
    throw Error("time alignment: the reference and the ME estimates overlap by fewer than " +
                std::to_string(o.min_overlap) + " samples per pair at every offset within +-" +
                std::to_string(o.search_range_s) + " s");
  const double coarse_best_s = (best - coarse) * o.coarse_step_s;
  for (int i = 0; i < static_cast<int>(c.size()); ++i)
    if (std::abs((i - coarse) * o.coarse_step_s - coarse_best_s) >= 0.25)
      r.next_best_correlation = std::max(r.next_best_correlation, c[static_cast<std::size_t>(i)]);

  // Fine: 1 ms steps over +-1 coarse step, then the vertex of a parabola.
  const int fine = static_cast<int>(std::lround(o.coarse_step_s / o.fine_step_s));
  double best_fine_s = coarse_best_s, best_fine = -2.0;
  std::vector<double> f(static_cast<std::size_t>(2 * fine + 1));
  int fi = 0;
  for (int i = -fine; i <= fine; ++i) {
    const double t = coarse_best_s + i * o.fine_step_s;
    f[static_cast<std::size_t>(i + fine)] = pooled(me, reference, t, nullptr, nullptr);
    if (f[static_cast<std::size_t>(i + fine)] > best_fine) {
      best_fine = f[static_cast<std::size_t>(i + fine)];
      best_fine_s = t;
      fi = i + fine;
    }
  }
  r.offset_s = best_fine_s;
  if (fi > 0 && fi + 1 < static_cast<int>(f.size())) {
    const double ym = f[static_cast<std::size_t>(fi - 1)], y0 = f[static_cast<std::size_t>(fi)],
                 yp = f[static_cast<std::size_t>(fi + 1)];
    const double den = ym - 2.0 * y0 + yp;
    if (den < 0.0) r.offset_s += 0.5 * (ym - yp) / den * o.fine_step_s;
  }
  r.correlation = pooled(me, reference, r.offset_s, &r.samples, &r.rms_difference_m);
  return r;
}

}  // namespace metrack::calibration
