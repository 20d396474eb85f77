#pragma once
// Stride events from one knee-flexion proxy: the distance between a thigh node
// and a shank node of the same leg (docs/dev/architecture.md#gait-analysis). Core: no I/O, no
// threads.
//
// Method, and why:
//  1. The stride period comes from the normalized autocorrelation of the
//     distance (NaN-aware: every lag sums over the pairs of valid samples only),
//     in blocks of about a minute, so that a treadmill whose speed changes
//     during a long session is followed. Autocorrelation uses the whole cycle
//     rather than one feature, so noise, n/a gaps and a second dip in a cycle
//     (the loading response in stance) do not mislead it as they would a
//     threshold. The lag is refined with a parabola through the peak.
//  2. One event per stride at the distance's minimum: knee flexion brings the
//     shank node towards the thigh node, and the swing-phase flexion peak
//     (60-70 deg) is by far the deepest and sharpest dip of the cycle, so its
//     time is well defined (a maximum, at full extension, is flat and its time
//     poorly defined). A sample is an event when it is the minimum of the
//     lightly smoothed distance within +-0.6 period (so the smaller stance dip,
//     0.4 period after the swing dip, never counts), when no sample within
//     +-0.15 period is in a gap or outside the recording (a gap could hide the
//     true minimum; runs of n/a up to 50 ms are bridged first), and when its dip is at least a
//     quarter of the typical one (standing still has no strides). Its time is refined with a
//     parabola through the three samples around the minimum, to a fraction of a frame.
//  The events mark the same phase of every cycle, not heel strike: stride
//  times, cadence and the left-right step time (both legs use the same feature)
//  are phase-independent, and the time-normalized curves start at the swing
//  dip (documented in the report).
#include <cstddef>
#include <span>
#include <vector>

namespace metrack::gait {

struct StrideEventOptions {
  double min_stride_s = 0.5;  // shortest stride looked for (cadence 240 steps/min)
  double max_stride_s = 3.0;  // longest (cadence 40 steps/min)
  double period_block_s = 60.0;
  // Moving-average length of the smoothing applied before finding the
  // minimum: short against the swing dip (~0.25 s wide), long against
  // frame-to-frame noise.
  double smoothing_s = 0.05;
  // n/a runs up to this long are bridged by linear interpolation (a dropped
  // frame or two cannot hide a dip); longer ones are gaps, near which no
  // event is taken.
  double max_bridged_gap_s = 0.05;
  double search_half_width_periods = 0.6;
  double clear_half_width_periods = 0.15;
  double min_relative_prominence = 0.25;
};

struct PeriodEstimate {
  double start_s = 0.0, end_s = 0.0;  // the block
  double period_s = 0.0;              // 0 = no periodicity found
  double correlation = 0.0;           // normalized autocorrelation at the period
};

struct StrideEvents {
  std::vector<double> time_s;          // events, ascending
  std::vector<PeriodEstimate> blocks;  // period estimates per block
  double period_s = 0.0;               // median of the blocks' periods (0 = none)
};

// Sample spacing of `time_s` (median difference); 0 for fewer than 2 samples.
double sample_interval_s(std::span<const double> time_s);

// NaN-aware centred moving average over `window` samples (odd): the mean of
// the valid samples of the window; NaN where the sample itself is n/a.
std::vector<double> moving_average(std::span<const double> x, std::size_t window);

// x with every run of at most `max_run` n/a samples between two valid ones
// replaced by linear interpolation; longer runs and runs at either end stay n/a.
std::vector<double> bridge_short_gaps(std::span<const double> x, std::size_t max_run);

// Stride period of x (uniformly sampled at dt_s) by autocorrelation; period 0
// when no lag in [min_stride_s, max_stride_s] correlates by at least 0.3.
PeriodEstimate estimate_period(std::span<const double> x, double dt_s,
                               const StrideEventOptions& options = {});

// time_s: ascending, uniformly spaced frame times; distance_m: NaN = n/a.
StrideEvents detect_stride_events(std::span<const double> time_s,
                                  std::span<const double> distance_m,
                                  const StrideEventOptions& options = {});

}  // namespace metrack::gait
