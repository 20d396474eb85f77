#include "core/gait/gait_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace metrack::gait {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double median_of(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

double mean_or_nan(const Stats& s) {
  return s.count > 0 ? s.mean : kNaN;
}

// First sample index with time >= t.
std::size_t index_at(const std::vector<double>& time_s, double t) {
  return static_cast<std::size_t>(std::lower_bound(time_s.begin(), time_s.end(), t) -
                                  time_s.begin());
}

// Consecutive events -> strides: an interval far from the local period (the
// median of its neighbours' intervals) has lost an event to a gap or holds a
// spurious one, and is left out.
void build_strides(LegReport& leg, const std::vector<double>& time_s, const GaitOptions& options) {
  const std::vector<double>& ev = leg.event_times_s;
  if (ev.empty()) return;
  leg.strides_cut = (time_s.front() < ev.front() ? 1 : 0) + (ev.back() < time_s.back() ? 1 : 0);
  std::vector<double> intervals;
  for (std::size_t i = 0; i + 1 < ev.size(); ++i) intervals.push_back(ev[i + 1] - ev[i]);
  constexpr std::size_t kNeighbours = 5;
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    const std::size_t lo = i >= kNeighbours ? i - kNeighbours : 0;
    const std::size_t hi = std::min(intervals.size(), i + kNeighbours + 1);
    const double local = median_of({intervals.begin() + static_cast<std::ptrdiff_t>(lo),
                                    intervals.begin() + static_cast<std::ptrdiff_t>(hi)});
    const double ratio = intervals[i] / local;
    if (ratio > options.max_stride_periods || ratio < options.min_stride_periods) {
      ++leg.strides_gap;
      continue;
    }
    leg.strides.push_back({ev[i], ev[i + 1]});
  }
}

void summarize_pair(PairStrides& ps, const std::vector<double>& time_s,
                    const std::vector<double>& y, const std::vector<Stride>& strides) {
  std::vector<double> mins, maxs, ranges;
  std::vector<double> sum(kCurvePoints, 0.0), sum_sq(kCurvePoints, 0.0), shift;
  int curves = 0;
  for (const Stride& s : strides) {
    const std::size_t a = index_at(time_s, s.start_s), b = index_at(time_s, s.end_s);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    bool valid = b > a;
    for (std::size_t i = a; i < b && valid; ++i) {
      valid = !std::isnan(y[i]);
      lo = std::min(lo, y[i]);
      hi = std::max(hi, y[i]);
    }
    std::vector<double> curve = valid ? normalized_stride(time_s, y, s) : std::vector<double>{};
    if (!valid || curve.empty()) {
      ++ps.strides_with_gaps;
      ps.min_m.push_back(kNaN);
      ps.max_m.push_back(kNaN);
      ps.range_m.push_back(kNaN);
      continue;
    }
    ps.min_m.push_back(lo);
    ps.max_m.push_back(hi);
    ps.range_m.push_back(hi - lo);
    mins.push_back(lo);
    maxs.push_back(hi);
    ranges.push_back(hi - lo);
    // Sums about the first curve's values keep the variance accurate for
    // distances whose spread is small against their size.
    if (shift.empty()) shift = curve;
    for (int k = 0; k < kCurvePoints; ++k) {
      const double v = curve[k] - shift[k];
      sum[k] += v;
      sum_sq[k] += v * v;
    }
    ++curves;
  }
  ps.min = stats_of(mins);
  ps.max = stats_of(maxs);
  ps.range = stats_of(ranges);
  ps.curve_mean_m.assign(kCurvePoints, kNaN);
  ps.curve_sd_m.assign(kCurvePoints, kNaN);
  for (int k = 0; k < kCurvePoints && curves > 0; ++k) {
    const double m = sum[k] / curves;
    ps.curve_mean_m[k] = shift[k] + m;
    if (curves > 1)
      ps.curve_sd_m[k] = std::sqrt(std::max(0.0, (sum_sq[k] - curves * m * m) / (curves - 1)));
  }
}

// From each event of `from` that starts a used stride, to the first event of
// `to` within that stride.
Stats step_times(const LegReport& from, const LegReport& to) {
  std::vector<double> steps;
  const std::vector<double>& ev = to.event_times_s;
  for (const Stride& s : from.strides) {
    const auto it = std::upper_bound(ev.begin(), ev.end(), s.start_s);
    if (it != ev.end() && *it < s.end_s) steps.push_back(*it - s.start_s);
  }
  return stats_of(steps);
}

}  // namespace

const char* to_string(Leg leg) {
  return leg == Leg::kLeft ? "left" : "right";
}

Leg leg_from_string(const std::string& word) {
  for (Leg l : kLegs)
    if (word == to_string(l)) return l;
  throw Error("leg \"" + word + "\" is neither left nor right");
}

int GaitReport::events_edited() const {
  int n = 0;
  for (const LegReport& l : legs) n += l.events_added + l.events_deleted + l.events_moved;
  return n;
}

Stats stats_of(const std::vector<double>& values) {
  Stats s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) {
    s.mean = s.sd = s.cv_percent = kNaN;
    return s;
  }
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / s.count;
  if (s.count < 2) {
    s.sd = s.cv_percent = kNaN;
    return s;
  }
  double ss = 0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / (s.count - 1));
  s.cv_percent = s.mean != 0 ? 100.0 * s.sd / s.mean : kNaN;
  return s;
}

double symmetry_index_percent(double left, double right) {
  const double mid = 0.5 * (left + right);
  return mid != 0 ? 100.0 * (right - left) / mid : kNaN;
}

const PairStrides& LegReport::knee() const {
  for (const PairStrides& p : pairs)
    if (p.pair == knee_pair) return p;
  throw Error("gait report: the " + std::string(to_string(leg)) + " knee pair " + knee_pair +
              " has no entry");
}

std::vector<double> normalized_stride(const std::vector<double>& time_s,
                                      const std::vector<double>& distance_m, const Stride& stride) {
  std::vector<double> out(kCurvePoints);
  if (time_s.size() < 2 || !(stride.end_s > stride.start_s)) return {};
  for (int k = 0; k < kCurvePoints; ++k) {
    const double t = stride.start_s + stride.duration_s() * k / (kCurvePoints - 1);
    std::size_t i = index_at(time_s, t);
    if (i >= time_s.size()) return {};
    if (i == 0) {
      if (t < time_s[0]) return {};
      i = 1;
    }
    const double t0 = time_s[i - 1], t1 = time_s[i];
    const double w = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0;
    const double v = (1 - w) * distance_m[i - 1] + w * distance_m[i];
    if (std::isnan(v)) return {};
    out[k] = v;
  }
  return out;
}

GaitReport analyze_gait(const GaitInput& given, const GaitOptions& options) {
  // A distance that is no measurement (infinite, or not above 0 m) is a gap,
  // as NaN is: the extrema and ranges below would otherwise report it.
  GaitInput input = given;
  for (GaitSeries& s : input.pairs)
    for (double& v : s.distance_m)
      if (!(std::isfinite(v) && v > 0.0)) v = std::nan("");
  const std::vector<double>& t = input.time_s;
  for (const GaitSeries& s : input.pairs)
    if (s.distance_m.size() != t.size())
      throw Error("gait: pair " + s.pair + " has " + std::to_string(s.distance_m.size()) +
                  " distances for " + std::to_string(t.size()) + " frame times");
  for (Leg l : kLegs) {
    const int k = input.knee_pair[index(l)];
    if (k < 0 || k >= static_cast<int>(input.pairs.size()))
      throw Error(std::string("gait: no knee pair for the ") + to_string(l) + " leg");
  }
  if (input.knee_pair[0] == input.knee_pair[1])
    throw Error("gait: both legs have the same knee pair " + input.pairs[input.knee_pair[0]].pair);
  // Every step below indexes by time (sample intervals, windows, strides):
  // a non-finite time would turn into an index far outside the series.
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]))
      throw Error("gait: frame time " + std::to_string(i) + " is not finite (" +
                  std::to_string(t[i]) + ")");
    if (i > 0 && !(t[i] > t[i - 1]))
      throw Error("gait: frame times are not ascending (frame " + std::to_string(i) + ": " +
                  std::to_string(t[i]) + " s after " + std::to_string(t[i - 1]) + " s)");
  }

  GaitReport report;
  if (!t.empty()) report.start_s = t.front(), report.end_s = t.back();

  // Every pair bridged over short n/a runs (and smoothed, if asked) once: the
  // ranges and curves of both legs use it.
  const double dt = sample_interval_s(t);
  std::size_t window = 1, max_run = 0;
  if (dt > 0 && options.rom_smoothing_s > 0)
    window = static_cast<std::size_t>(std::lround(options.rom_smoothing_s / dt)) | 1;
  if (dt > 0) max_run = static_cast<std::size_t>(options.events.max_bridged_gap_s / dt);
  std::vector<std::vector<double>> smoothed;
  for (const GaitSeries& s : input.pairs) {
    std::vector<double> b = bridge_short_gaps(s.distance_m, max_run);
    smoothed.push_back(window > 1 ? moving_average(b, window) : std::move(b));
  }

  for (Leg l : kLegs) {
    LegReport& leg = report.legs[static_cast<std::size_t>(index(l))];
    leg.leg = l;
    const GaitSeries& knee = input.pairs[input.knee_pair[index(l)]];
    leg.knee_pair = knee.pair;
    const StrideEvents ev = detect_stride_events(t, knee.distance_m, options.events);
    leg.detected_event_times_s = ev.time_s;
    EditedEvents edited =
        t.empty() ? EditedEvents{ev.time_s}
                  : apply_stride_edits(ev.time_s, input.edits[static_cast<std::size_t>(index(l))],
                                       t.front(), t.back(), to_string(l));
    leg.event_times_s = std::move(edited.time_s);
    leg.events_added = edited.added;
    leg.events_deleted = edited.deleted;
    leg.events_moved = edited.moved;
    for (std::string& w : edited.not_applied)
      report.warnings.push_back("stride event edit not applied: " + std::move(w));
    leg.period_estimate_s = ev.period_s;
    build_strides(leg, t, options);
    std::vector<double> durations;
    for (const Stride& s : leg.strides) durations.push_back(s.duration_s());
    leg.stride_time_s = stats_of(durations);
    leg.cadence_steps_per_min = leg.stride_time_s.count > 0 ? 120.0 / leg.stride_time_s.mean : kNaN;
    for (std::size_t p = 0; p < input.pairs.size(); ++p) {
      PairStrides ps;
      ps.pair = input.pairs[p].pair;
      summarize_pair(ps, t, smoothed[p], leg.strides);
      leg.pairs.push_back(std::move(ps));
    }
    if (leg.strides.empty())
      report.warnings.push_back(std::string("no strides of the ") + to_string(l) +
                                " leg found in " + knee.pair + " (no periodic knee motion)");
  }

  const LegReport& left = report.leg(Leg::kLeft);
  const LegReport& right = report.leg(Leg::kRight);
  std::vector<double> all;
  for (const LegReport& leg : report.legs)
    for (const Stride& s : leg.strides) all.push_back(s.duration_s());
  const Stats both = stats_of(all);
  report.cadence_steps_per_min = both.count > 0 ? 120.0 / both.mean : kNaN;
  report.step_time_left_to_right_s = step_times(left, right);
  report.step_time_right_to_left_s = step_times(right, left);

  const auto add = [&](std::string name, std::string unit, double l, double r) {
    report.symmetry.push_back(
        {std::move(name), std::move(unit), l, r, symmetry_index_percent(l, r)});
  };
  add("stride time", "s", mean_or_nan(left.stride_time_s), mean_or_nan(right.stride_time_s));
  add("cadence", "steps/min", left.cadence_steps_per_min, right.cadence_steps_per_min);
  add("step time", "s", mean_or_nan(report.step_time_right_to_left_s),
      mean_or_nan(report.step_time_left_to_right_s));
  add("stride time CV", "%", left.stride_time_s.cv_percent, right.stride_time_s.cv_percent);
  add("knee-pair distance min", "m", mean_or_nan(left.knee().min), mean_or_nan(right.knee().min));
  add("knee-pair distance max", "m", mean_or_nan(left.knee().max), mean_or_nan(right.knee().max));
  add("knee-pair range of motion", "m", mean_or_nan(left.knee().range),
      mean_or_nan(right.knee().range));

  // Per-interval trends: strides are assigned to the interval they start in.
  if (!t.empty() && options.trend_interval_s > 0) {
    const double span = report.end_s - report.start_s;
    const int n = std::max(1, static_cast<int>(std::ceil(span / options.trend_interval_s)));
    for (int k = 0; k < n; ++k) {
      TrendInterval ti;
      ti.start_s = report.start_s + k * options.trend_interval_s;
      ti.end_s = std::min(report.end_s, ti.start_s + options.trend_interval_s);
      for (const LegReport& leg : report.legs) {
        const auto li = static_cast<std::size_t>(index(leg.leg));
        std::vector<double> d, r;
        const std::vector<double>& knee_range = leg.knee().range_m;
        for (std::size_t s = 0; s < leg.strides.size(); ++s) {
          const double st = leg.strides[s].start_s;
          if (st < ti.start_s || (st >= ti.end_s && k + 1 < n)) continue;
          d.push_back(leg.strides[s].duration_s());
          if (!std::isnan(knee_range[s])) r.push_back(knee_range[s]);
        }
        const Stats sd = stats_of(d);
        ti.strides[li] = sd.count;
        ti.stride_time_s[li] = mean_or_nan(sd);
        ti.cadence_steps_per_min[li] = sd.count > 0 ? 120.0 / sd.mean : kNaN;
        ti.knee_range_m[li] = mean_or_nan(stats_of(r));
      }
      report.trends.push_back(ti);
    }
  }
  return report;
}

}  // namespace metrack::gait
