#include "core/plausible_range.h"

#include <array>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace metrack {

namespace {

constexpr std::array kTable{
    range::kSampleRateHz,      range::kFrameSize,          range::kFullScaleV,
    range::kShuntOhm,          range::kCarrierFrequencyHz, range::kCoilMomentPerAmpereM2,
    range::kDriveRmsV,         range::kCenterFrequencyHz,  range::kBandwidthHz,
    range::kGainDb,            range::kSensitivityVPerT,   range::kPhaseDeg,
    range::kCalibrationWeight, range::kDistanceM,          range::kPositionM,
    range::kTimeS,             range::kDurationS,          range::kStrideTimeS,
    range::kCadenceStepsPerMin, range::kStrideTimeCvPercent, range::kKneeFlexionDeg,
};

// %g with enough digits that a bound reads as written in the table.
std::string number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

}  // namespace

std::span<const PlausibleRange> plausible_ranges() { return kTable; }

bool in_range(const PlausibleRange& r, double value) {
  if (!std::isfinite(value)) return false;
  if (r.min_exclusive ? !(value > r.min) : !(value >= r.min)) return false;
  return value <= r.max;
}

std::string describe_range(const PlausibleRange& r) {
  std::string s = (r.min_exclusive ? "(" : "[") + number(r.min) + ", " + number(r.max) + "]";
  if (!r.unit.empty()) s += " " + std::string(r.unit);
  return s;
}

double check_range(const PlausibleRange& r, double value, const std::string& where) {
  if (in_range(r, value)) return value;
  throw Error(where + ": " + number(value) + " is outside the plausible range of " +
              std::string(r.key) + ", " + describe_range(r) + " (" + std::string(r.why) + ")");
}

}  // namespace metrack
