#include "core/characterization/averaging.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/error.h"

namespace metrack::characterization {

double transfer_random_error(double coherence, std::size_t averages) {
  if (averages == 0 || !(coherence > 0.0)) return std::numeric_limits<double>::infinity();
  const double g2 = std::min(coherence, 1.0);
  return std::sqrt((1.0 - g2) / (2.0 * static_cast<double>(averages) * g2));
}

AveragingProgress averaging_progress(const dsp::TransferEstimate& t, double band_low_hz,
                                     double band_high_hz, double ready_error) {
  AveragingProgress p;
  p.averages = t.segments;
  p.band_low_hz = band_low_hz;
  p.band_high_hz = band_high_hz;
  std::size_t bins = 0;
  double peak = -1.0, sum_coherence = 0.0;
  p.min_coherence = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < t.frequency_hz.size(); ++k) {
    const double f = t.frequency_hz[k];
    if (f < band_low_hz || f > band_high_hz) continue;
    ++bins;
    const double g2 = k < t.coherence.size() ? t.coherence[k] : 0.0;
    const double eps = transfer_random_error(g2, t.segments);
    if (bins == 1 || eps > p.worst_error) {
      p.worst_error = eps;
      p.worst_error_hz = f;
    }
    p.min_coherence = std::min(p.min_coherence, g2);
    sum_coherence += g2;
    const double mag = k < t.h_v_per_t.size() ? std::abs(t.h_v_per_t[k]) : 0.0;
    if (mag > peak) {
      peak = mag;
      p.resonance_hz = f;
      p.error_at_resonance = eps;
      p.coherence_at_resonance = g2;
    }
  }
  if (bins == 0) {
    char band[64];  // "10 and 2000 Hz", not std::to_string's "10.000000"
    std::snprintf(band, sizeof band, "%g and %g", band_low_hz, band_high_hz);
    throw Error(std::string("characterization: no frequency bin between ") + band + " Hz");
  }
  p.mean_coherence = sum_coherence / static_cast<double>(bins);
  p.ready = p.worst_error < ready_error;
  return p;
}

}  // namespace metrack::characterization
