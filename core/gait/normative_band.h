#pragma once
// Normative bands: what healthy adults' gait parameters and curves look like
// in a published data set, and which of a session's values lie outside
// (docs/dev/decisions/0046-normative-bands-and-visits.md). Core: plain values;
// the band files are read by io/normative_band.h.
//
// A band is the published mean +- 1 SD (the corridor clinical gait reports
// draw); a value is outside when it lies below mean - SD or above mean + SD.
// Every band carries its citation: the paper, and the file its numbers came
// from, so that a report can name what it compares against.
#include <string>
#include <vector>

#include "core/gait/gait_analysis.h"

namespace metrack::gait {

struct BandSource {
  std::string citation;    // authors, year, title, journal
  std::string population;  // who was measured, and how many
  std::string speed;       // the walking condition
  std::string data_file;   // where the numbers were taken from (repository, path, commit)
  std::string derivation;  // how the stored numbers follow from the source's ("" = verbatim)
};

// One gait parameter's band. `parameter` and `unit` are the gait report's
// (GaitReport::symmetry names: "stride time" in "s", "cadence" in
// "steps/min", "stride time CV" in "%").
struct ParameterBand {
  std::string parameter, unit;
  double mean = 0.0, sd = 0.0;
  BandSource source;
  double low() const { return mean - sd; }
  double high() const { return mean + sd; }
};

// A stride-normalized curve's band: mean and SD at 0, 1, ..., 100 % of the
// stride (kCurvePoints each). `curve` names the quantity ("knee flexion").
struct CurveBand {
  std::string curve, unit;
  std::vector<double> mean, sd;
  BandSource source;
};

struct NormativeBand {
  std::string name;   // what --band selects, e.g. "adult-treadmill"
  std::string title;  // one line for the report
  std::vector<ParameterBand> parameters;
  std::vector<CurveBand> curves;
  // The band of a parameter / curve, or nullptr when this band has none.
  const ParameterBand* parameter(const std::string& name, const std::string& unit) const;
  const CurveBand* curve(const std::string& name) const;
};

enum class BandMark { kInside, kBelow, kAbove, kNoValue };
const char* to_string(BandMark mark);  // "inside", "below", "above", "n/a"

// Where `value` lies against [low, high]; kNoValue for a NaN value.
BandMark mark_value(double low, double high, double value);
inline BandMark mark_value(const ParameterBand& band, double value) {
  return mark_value(band.low(), band.high(), value);
}
// Point by point; throws metrack::Error when the curve does not have the
// band's kCurvePoints points.
std::vector<BandMark> mark_curve(const CurveBand& band, const std::vector<double>& curve);

// A parameter of the gait report against its band, per leg.
struct ParameterMark {
  std::string parameter, unit;
  double left = 0.0, right = 0.0;
  const ParameterBand* band = nullptr;  // nullptr: the band has none for it
  BandMark left_mark = BandMark::kNoValue, right_mark = BandMark::kNoValue;
};
// Every symmetry row of `report` (its parameters, in its order) marked
// against `band`; rows without a band keep band == nullptr.
std::vector<ParameterMark> mark_parameters(const GaitReport& report, const NormativeBand& band);

// Resamples a curve given at ascending `percent` points (0 first, 100 last)
// to kCurvePoints points at 0, 1, ..., 100 % by linear interpolation, as
// normalized_stride() resamples a stride. Throws metrack::Error on a grid that
// is not ascending from 0 to 100 or sizes that differ.
std::vector<double> resample_to_curve_points(const std::vector<double>& percent,
                                             const std::vector<double>& values);

}  // namespace metrack::gait
