#pragma once
// Gait parameters from a session's per-pair distances (docs/dev/architecture.md#gait-analysis).
// Core: no Qt, no file I/O, no threads; plain values in, one value-type report out.
//
// Each leg's knee pair (its thigh node and its shank node, a knee-flexion
// proxy, see knee_pairs.h) gives that leg's stride events (stride_events.h).
// A stride runs from one event to the next; every pair's distance is then
// summarized over the leg's strides (range of motion, time-normalized curves).
// Strides cut by the start or end of the recording, and strides that an n/a
// gap makes unusable, are left out and counted, never silently absorbed.
#include <array>
#include <string>
#include <vector>

#include "core/gait/stride_edits.h"
#include "core/gait/stride_events.h"

namespace metrack::gait {

enum class Leg { kLeft = 0, kRight = 1 };
inline constexpr std::array<Leg, 2> kLegs = {Leg::kLeft, Leg::kRight};
const char* to_string(Leg leg);  // "left", "right"
// "left", "right"; throws metrack::Error naming the word otherwise.
Leg leg_from_string(const std::string& word);
inline int index(Leg leg) {
  return static_cast<int>(leg);
}

inline constexpr int kCurvePoints = 101;  // 0, 1, ..., 100 % of the stride

struct GaitSeries {
  std::string pair;                // "A0-S1"
  std::vector<double> distance_m;  // per frame, NaN = n/a
};

struct GaitInput {
  std::vector<double> time_s;               // ascending, uniformly spaced frame times
  std::vector<GaitSeries> pairs;            // every pair to summarize, the knee pairs among them
  std::array<int, 2> knee_pair = {-1, -1};  // index into pairs, per leg (index(Leg))
  // Stride events edited by hand, per leg, in the order made (stride_edits.h): applied to
  // the detected events before the strides are built.
  std::array<std::vector<StrideEdit>, 2> edits;
};

struct GaitOptions {
  StrideEventOptions events;
  // A stride is two consecutive events at most this many local stride periods
  // apart (the median of the neighbouring intervals); a longer interval has
  // lost an event to a gap and is left out.
  double max_stride_periods = 1.5;
  double min_stride_periods = 0.6;
  double trend_interval_s = 60.0;  // per-minute trends
  // Ranges and curves are taken from the distance smoothed over this long (a
  // centred moving average; 0 = the raw frames). Raw by default: on the
  // simulated rig a 50 ms average takes 0.09 cm off the 2.5 cm knee-pair range
  // at 1 m/s (the swing dip is sharp), more than the noise adds (0.08 cm).
  double rom_smoothing_s = 0.0;
};

// Mean, sample SD and coefficient of variation (SD / mean x 100) of a set of
// values; NaN when there are too few (mean: 1, SD and CV: 2).
struct Stats {
  int count = 0;
  double mean = 0.0, sd = 0.0, cv_percent = 0.0;
};
Stats stats_of(const std::vector<double>& values);

struct Stride {
  double start_s = 0.0, end_s = 0.0;
  double duration_s() const { return end_s - start_s; }
};

// One pair's distance over one leg's strides.
struct PairStrides {
  std::string pair;
  // Per used stride (same order as LegReport::strides): NaN where the pair
  // has an n/a sample in the stride (that stride is left out of its figures).
  std::vector<double> min_m, max_m, range_m;
  Stats min, max, range;  // over the strides where the pair is valid
  int strides_with_gaps = 0;
  // Time-normalized curve: point k at k % of the stride, mean and SD over
  // the strides where the pair is valid.
  std::vector<double> curve_mean_m, curve_sd_m;  // kCurvePoints each (NaN if no stride)
};

struct LegReport {
  Leg leg = Leg::kLeft;
  std::string knee_pair;
  std::vector<double> event_times_s;  // every event used: detected, then edited by hand
  std::vector<double> detected_event_times_s;  // as the detector found them
  int events_added = 0, events_deleted = 0, events_moved = 0;  // edits applied
  std::vector<Stride> strides;        // used strides, ascending
  int strides_cut = 0;                // partial strides before the first and after the last event
  int strides_gap = 0;                // intervals that lost an event to an n/a gap (or too short)
  Stats stride_time_s;
  double cadence_steps_per_min = 0.0;  // 120 / mean stride time (two steps per stride)
  double period_estimate_s = 0.0;      // autocorrelation, median of the blocks
  std::vector<PairStrides> pairs;      // same order as GaitInput::pairs
  const PairStrides& knee() const;     // the knee pair's entry
};

// Left-right symmetry index of one parameter: (R - L) / (0.5 (R + L)) x 100.
// Positive = the right leg's value is larger.
struct Symmetry {
  std::string parameter;  // "stride time"
  std::string unit;       // "s"
  double left = 0.0, right = 0.0;
  double si_percent = 0.0;
};
double symmetry_index_percent(double left, double right);

struct TrendInterval {
  double start_s = 0.0, end_s = 0.0;
  std::array<int, 2> strides = {0, 0};           // strides starting in the interval, per leg
  std::array<double, 2> stride_time_s = {0, 0};  // mean, NaN without strides
  std::array<double, 2> cadence_steps_per_min = {0, 0};
  std::array<double, 2> knee_range_m = {0, 0};  // mean knee-pair range
};

struct GaitReport {
  std::array<LegReport, 2> legs;  // index(Leg)
  double start_s = 0.0, end_s = 0.0;
  // Both legs' strides together: 120 / mean stride time.
  double cadence_steps_per_min = 0.0;
  // Step time: from an event of one leg to the next event of the other (the
  // same phase of the cycle on both legs). A right step ends with the right
  // leg's event, so right step time = left -> right.
  Stats step_time_left_to_right_s, step_time_right_to_left_s;
  std::vector<Symmetry> symmetry;
  std::vector<TrendInterval> trends;
  std::vector<std::string> warnings;  // the edits left unapplied among them
  // Edits of stride events applied, both legs (0: the events are the detector's).
  int events_edited() const;
  const LegReport& leg(Leg l) const { return legs[static_cast<std::size_t>(index(l))]; }
};

// Throws metrack::Error on an input that cannot be analysed (series of
// another length than time_s, a knee pair index out of range); a session
// without gait gives a report with no strides and a warning.
GaitReport analyze_gait(const GaitInput& input, const GaitOptions& options = {});

// One stride's distance resampled at kCurvePoints points from start to end
// (linear interpolation); empty when a needed sample is n/a.
std::vector<double> normalized_stride(const std::vector<double>& time_s,
                                      const std::vector<double>& distance_m, const Stride& stride);

}  // namespace metrack::gait
