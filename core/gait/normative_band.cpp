#include "core/gait/normative_band.h"

#include <cmath>

#include "core/error.h"

namespace metrack::gait {

const ParameterBand* NormativeBand::parameter(const std::string& name,
                                              const std::string& unit) const {
  for (const ParameterBand& p : parameters)
    if (p.parameter == name && p.unit == unit) return &p;
  return nullptr;
}

const CurveBand* NormativeBand::curve(const std::string& name) const {
  for (const CurveBand& c : curves)
    if (c.curve == name) return &c;
  return nullptr;
}

const char* to_string(BandMark mark) {
  switch (mark) {
    case BandMark::kInside: return "inside";
    case BandMark::kBelow: return "below";
    case BandMark::kAbove: return "above";
    case BandMark::kNoValue: break;
  }
  return "n/a";
}

BandMark mark_value(double low, double high, double value) {
  if (std::isnan(value)) return BandMark::kNoValue;
  if (value < low) return BandMark::kBelow;
  if (value > high) return BandMark::kAbove;
  return BandMark::kInside;
}

std::vector<BandMark> mark_curve(const CurveBand& band, const std::vector<double>& curve) {
  if (curve.size() != static_cast<std::size_t>(kCurvePoints) ||
      band.mean.size() != curve.size() || band.sd.size() != curve.size())
    throw Error("normative band \"" + band.curve + "\": a curve of " +
                std::to_string(curve.size()) + " points against a band of " +
                std::to_string(band.mean.size()) + " (both need " +
                std::to_string(kCurvePoints) + ")");
  std::vector<BandMark> out;
  out.reserve(curve.size());
  for (std::size_t k = 0; k < curve.size(); ++k)
    out.push_back(mark_value(band.mean[k] - band.sd[k], band.mean[k] + band.sd[k], curve[k]));
  return out;
}

std::vector<ParameterMark> mark_parameters(const GaitReport& report, const NormativeBand& band) {
  std::vector<ParameterMark> out;
  for (const Symmetry& s : report.symmetry) {
    ParameterMark m{s.parameter, s.unit, s.left, s.right, band.parameter(s.parameter, s.unit)};
    if (m.band) {
      m.left_mark = mark_value(*m.band, s.left);
      m.right_mark = mark_value(*m.band, s.right);
    }
    out.push_back(m);
  }
  return out;
}

std::vector<double> resample_to_curve_points(const std::vector<double>& percent,
                                             const std::vector<double>& values) {
  if (percent.size() != values.size())
    throw Error("curve: " + std::to_string(percent.size()) + " percent points but " +
                std::to_string(values.size()) + " values");
  if (percent.size() < 2 || percent.front() != 0.0 || percent.back() != 100.0)
    throw Error("curve: the percent points must run from 0 to 100");
  for (std::size_t k = 1; k < percent.size(); ++k)
    if (!(percent[k] > percent[k - 1]))
      throw Error("curve: the percent points must ascend (" + std::to_string(percent[k - 1]) +
                  " then " + std::to_string(percent[k]) + ")");
  std::vector<double> out(kCurvePoints);
  std::size_t j = 0;
  for (int k = 0; k < kCurvePoints; ++k) {
    const double x = static_cast<double>(k);
    while (j + 2 < percent.size() && percent[j + 1] < x) ++j;
    const double w = (x - percent[j]) / (percent[j + 1] - percent[j]);
    out[static_cast<std::size_t>(k)] = values[j] + w * (values[j + 1] - values[j]);
  }
  return out;
}

}  // namespace metrack::gait
