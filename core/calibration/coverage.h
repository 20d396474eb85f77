#pragma once
// How much of a pair's range the training data covers (the calibration
// wizard's Collect page, live and for loaded recordings; paper 3.3: training
// on gait alone, which spans a few centimetres per pair, extrapolates badly to
// the wand's 10-60 cm).
//
// A sample counts when the engine produced a distance for it (valid) and the
// reference distance is finite and within max_distance_m, as the training
// itself counts (io/jobs/calibrate.h). The histogram covers [low_m, high_m)
// in bins of bin_m; samples outside it count towards in_range() (when within
// max_distance_m) but fall in no bin.
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace metrack::calibration {

struct CoverageLimits {
  double low_m = 0.10, high_m = 0.60, bin_m = 0.05;  // the histogram: 10 bins of 5 cm
  double max_distance_m = 0.6;                        // training range (calibrate --max-distance)
  std::size_t min_samples = 27;                       // one per weight: fewer is an error
  double narrow_span_m = 0.10;  // a span below this is warned about (extrapolation)
};

class PairCoverage {
 public:
  explicit PairCoverage(const CoverageLimits& limits = {});

  void add(double reference_m, bool valid);
  void clear();

  std::size_t samples() const { return samples_; }    // everything added
  std::size_t in_range() const { return in_range_; }  // what training would use
  double min_m() const { return min_m_; }             // of the in-range samples; NaN if none
  double max_m() const { return max_m_; }
  double span_m() const;                               // max - min; 0 if none
  const std::vector<std::size_t>& histogram() const { return bins_; }
  double bin_low_m(std::size_t bin) const;
  const CoverageLimits& limits() const { return limits_; }

  enum class Verdict { kOk, kNarrow, kTooFew };
  Verdict verdict() const;
  // "" when fine; else one sentence for the page ("812 samples cover only
  // 4.1 cm (31.2-35.3 cm): ...").
  std::string message() const;

 private:
  CoverageLimits limits_;
  std::vector<std::size_t> bins_;
  std::size_t samples_ = 0, in_range_ = 0;
  double min_m_ = std::numeric_limits<double>::quiet_NaN();
  double max_m_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace metrack::calibration
