#include "core/dsp/peak_filter.h"

#include <cmath>

#include "core/units.h"

namespace metrack::dsp {

BiquadCoefficients peak_filter(const PeakFilterParams& p) {
  const double v0 = db_to_amplitude(p.gain_db);
  const double h0 = v0 - 1.0;
  const double d = -std::cos(kTwoPi * p.center_frequency_hz / p.sample_rate_hz);
  const double t = std::tan(kPi * p.bandwidth_hz / p.sample_rate_hz);
  const double c = p.gain_db >= 0.0 ? (t - 1.0) / (t + 1.0) : (t - v0) / (t + v0);
  // Expanding 1 + (H0/2)(1 - A) over A's denominator: numerator minus allpass
  // numerator is (1 + c)(1 - z^-2).
  const double k = 0.5 * h0 * (1.0 + c);
  BiquadCoefficients q;
  q.b0 = 1.0 + k;
  q.b1 = d * (1.0 - c);
  q.b2 = -c - k;
  q.a1 = d * (1.0 - c);
  q.a2 = -c;
  return q;
}

double peak_filter_magnitude(const PeakFilterParams& p, double frequency_hz) {
  const double g = std::abs(p.gain_db);
  const double v0 = db_to_amplitude(g);
  const double w = kTwoPi * frequency_hz / p.sample_rate_hz;
  const double wc = kTwoPi * p.center_frequency_hz / p.sample_rate_hz;
  const double delta = std::cos(w) - std::cos(wc);
  const double beta = std::tan(kPi * p.bandwidth_hz / p.sample_rate_hz);
  const double s2 = beta * beta * std::sin(w) * std::sin(w);
  const double boost = std::sqrt((delta * delta + v0 * v0 * s2) / (delta * delta + s2));
  return p.gain_db >= 0.0 ? boost : 1.0 / boost;
}

}  // namespace metrack::dsp
