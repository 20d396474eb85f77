#include "core/characterization/workbench_view.h"

#include <algorithm>
#include <cmath>

#include "core/units.h"

namespace metrack::characterization {

TransferCurves transfer_curves(const dsp::TransferEstimate& t, double low_hz, double high_hz,
                               std::size_t max_points, double reference_sensitivity_v_per_t) {
  TransferCurves c;
  std::size_t first = t.frequency_hz.size(), last = 0;
  for (std::size_t k = 0; k < t.frequency_hz.size(); ++k)
    if (t.frequency_hz[k] >= low_hz && t.frequency_hz[k] <= high_hz) {
      first = std::min(first, k);
      last = k;
    }
  if (first > last) return c;
  const std::size_t bins = last - first + 1;
  const std::size_t step =
      std::max<std::size_t>(1, (bins + max_points - 1) / std::max<std::size_t>(max_points, 1));
  for (std::size_t k = first; k <= last; k += step) {
    c.frequency_hz.push_back(t.frequency_hz[k]);
    c.me_asd_v_per_rthz.push_back(k < t.asd_y_v_per_rthz.size() ? t.asd_y_v_per_rthz[k] : 0.0);
    c.reference_asd_t_per_rthz.push_back(k < t.asd_v_t_per_rthz.size() ? t.asd_v_t_per_rthz[k]
                                                                       : 0.0);
    if (reference_sensitivity_v_per_t > 0.0)
      c.reference_asd_v_per_rthz.push_back(reference_sensitivity_v_per_t *
                                           c.reference_asd_t_per_rthz.back());
    const std::complex<double> h = k < t.h_v_per_t.size() ? t.h_v_per_t[k] : 0.0;
    c.magnitude_db.push_back(20.0 * std::log10(std::max(std::abs(h), 1e-300)));
    c.phase_deg.push_back(rad_to_deg(std::arg(h)));
    c.coherence.push_back(k < t.coherence.size() ? t.coherence[k] : 0.0);
  }
  return c;
}

std::vector<double> element_level_db(const Element& e, double sample_rate_hz,
                                     std::span<const double> frequency_hz,
                                     double relative_to_v_per_t) {
  const dsp::SensorResponse s = dsp::SensorResponse::of(e, sample_rate_hz);
  std::vector<double> out;
  out.reserve(frequency_hz.size());
  const double scale = relative_to_v_per_t > 0.0 ? 1.0 / relative_to_v_per_t : 1.0;
  // sensor_model_magnitude is 1 at fc (the peak): S is the level there.
  for (const double f : frequency_hz)
    out.push_back(20.0 * std::log10(std::max(
                             scale * e.sensitivity_v_per_t * dsp::sensor_model_magnitude(s, f),
                             1e-300)));
  return out;
}

std::vector<double> fit_residual_db(const SensorFit& fit) {
  const std::size_t n = std::min(fit.refined_db.size(), fit.measured.level_db.size());
  std::vector<double> r(n);
  for (std::size_t k = 0; k < n; ++k) r[k] = fit.refined_db[k] - fit.measured.level_db[k];
  return r;
}

std::optional<ElementChange> element_change(const Element& previous, double center_frequency_hz,
                                            double sensitivity_v_per_t) {
  if (!(previous.center_frequency_hz > 0.0) || !(previous.sensitivity_v_per_t > 0.0))
    return std::nullopt;
  return ElementChange{center_frequency_hz - previous.center_frequency_hz,
                       sensitivity_v_per_t / previous.sensitivity_v_per_t};
}

}  // namespace metrack::characterization
