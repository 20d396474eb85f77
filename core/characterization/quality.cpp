#include "core/characterization/quality.h"

#include <cmath>
#include <cstdio>

namespace metrack::characterization {

namespace {
std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}
}  // namespace

QualityVerdict assess_fit(const SensorFit& fit, const std::optional<Element>& previous,
                          const std::string& element_name, const QualityLimits& limits) {
  QualityVerdict v;
  auto& p = v.problems;
  if (!(fit.mean_coherence >= limits.min_mean_coherence))
    p.push_back(
        fmt("coherence %.2f over the fit band, below %.2f: the element does not follow "
            "the Helmholtz field (wrong channel, loose cable, coil off?)",
            fit.mean_coherence, limits.min_mean_coherence));
  if (!(fit.refined.error_db <= limits.max_error_db))
    p.push_back(
        fmt("model error %.2f dB, above %.2f dB: the peak model does not describe this "
            "response",
            fit.refined.error_db, limits.max_error_db));
  const double g = fit.response.gain_db;
  if (!(g >= limits.min_gain_db && g <= limits.max_gain_db))
    p.push_back(
        fmt("G %.1f dB, outside %.0f to %.0f dB", g, limits.min_gain_db, limits.max_gain_db));
  const double s = fit.sensitivity_v_per_t;
  if (!(s > 0.0) || !std::isfinite(s))
    p.push_back(fmt("sensitivity %g V/T is not a positive number", s));
  const double fc = fit.response.center_frequency_hz;
  if (!std::isfinite(fc) || !std::isfinite(fit.response.bandwidth_hz) ||
      !(fit.response.bandwidth_hz > 0.0))
    p.push_back("the fitted resonance is not a finite frequency and bandwidth");
  if (previous) {
    const double shift = fc - previous->center_frequency_hz;
    if (!(std::abs(shift) <= limits.max_fc_shift_hz))
      p.push_back(fmt("fc %.1f Hz is %.1f Hz from ", fc, std::abs(shift)) + element_name +
                  fmt("'s %.1f Hz in the rig (limit %.0f Hz): a sweep of another element?",
                      previous->center_frequency_hz, limits.max_fc_shift_hz));
    const double ratio = s / previous->sensitivity_v_per_t;
    if (s > 0.0 &&
        !(ratio <= limits.max_sensitivity_ratio && ratio >= 1.0 / limits.max_sensitivity_ratio))
      p.push_back(fmt("sensitivity %.1f kV/T is %.2f times ", s / 1e3, ratio) + element_name +
                  fmt("'s %.1f kV/T in the rig (limit a factor of %.0f): another element, or the "
                      "wrong reference sensitivity or input gain?",
                      previous->sensitivity_v_per_t / 1e3, limits.max_sensitivity_ratio));
  }
  return v;
}

}  // namespace metrack::characterization
