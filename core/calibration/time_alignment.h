#pragma once
// Aligning an optical reference in time with the ME estimates
// (docs/dev/architecture.md#calibration; calibration wizard page 3). The motion-capture system and
// the audio interface run on separate clocks, so a reference file's time stamps are off
// by an unknown constant. The offset is found as the one that makes the
// reference distances most alike the uncalibrated ME distances of every pair:
// the Pearson correlation (insensitive to the uncalibrated estimates' scale
// and bias) of the two series, pooled over the pairs, maximized by a coarse
// search (+-2 s in 10 ms steps), a fine search (1 ms steps around the best)
// and a parabola through the fine peak.
//
// Convention: a reference sample stamped t_ref happened at ME time
// t_ref + offset_s (so offset_s > 0: the reference clock is behind).
#include <cstddef>
#include <vector>

namespace metrack::calibration {

struct TimeSeries {
  std::vector<double> time_s;  // increasing
  std::vector<double> value;   // NaN where invalid
};

struct AlignmentOptions {
  double search_range_s = 2.0;
  double coarse_step_s = 0.01;
  double fine_step_s = 0.001;
  // Below this standard deviation of every pair's reference distance the
  // recording holds too little motion for a unique offset.
  double min_motion_m = 0.01;
  // Fewer ME samples that overlap the shifted reference than this (per pair,
  // at the best offset): refused.
  std::size_t min_overlap = 200;
};

struct AlignmentResult {
  double offset_s = 0.0;
  double correlation = 0.0;            // pooled over the pairs at offset_s, -1..1
  double next_best_correlation = 0.0;  // best coarse candidate >= 0.25 s away (ambiguity)
  double rms_difference_m = 0.0;    // ME minus reference at offset_s, uncalibrated (bias included)
  std::size_t samples = 0;          // ME samples compared at offset_s, all pairs
  double reference_motion_m = 0.0;  // the largest per-pair standard deviation of the reference
};

// me[p], reference[p]: pair p's uncalibrated ME distances (on the ME clock)
// and reference distances (on the reference clock). Throws metrack::Error
// naming the problem: pair counts that differ, too little motion, too little
// overlap at every offset.
AlignmentResult align_reference(const std::vector<TimeSeries>& me,
                                const std::vector<TimeSeries>& reference,
                                const AlignmentOptions& options = {});

// The pooled correlation at one offset (what the search maximizes); samples
// counts the ME samples that overlapped.
double alignment_correlation(const std::vector<TimeSeries>& me,
                             const std::vector<TimeSeries>& reference, double offset_s,
                             std::size_t* samples = nullptr);

}  // namespace metrack::calibration
