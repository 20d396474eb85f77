#include "core/dsp/resonator.h"

#include <cmath>
#include <complex>

#include "core/units.h"

namespace metrack::dsp {

BiquadCoefficients mechanical_resonator(const SensorResponse& s) {
  const double fs = s.sample_rate_hz;
  const double w0 = kTwoPi * s.center_frequency_hz;
  const double x = w0 / (2.0 * fs);
  const double k = w0 / std::tan(x);  // bilinear constant prewarped at w0
  // Local slope of the bilinear frequency map at w0: widen the analog
  // bandwidth so that the digital one is fb.
  const double warp = x / (std::sin(x) * std::cos(x));
  const double a = kTwoPi * s.bandwidth_hz * warp;
  const double b = w0 * w0;
  const double g = db_to_amplitude(s.gain_db);
  const double v0 = db_to_amplitude(-s.gain_db);
  const double c0 = (v0 - 1.0) * w0 * a;
  const double a0 = k * k + a * k + b;
  BiquadCoefficients q;
  q.b0 = g * (k * k + a * k + b + c0) / a0;
  q.b1 = g * (-2.0 * k * k + 2.0 * b + 2.0 * c0) / a0;
  q.b2 = g * (k * k - a * k + b + c0) / a0;
  q.a1 = (-2.0 * k * k + 2.0 * b) / a0;
  q.a2 = (k * k - a * k + b) / a0;
  return q;
}

double mechanical_residual_phase_rad(const SensorResponse& s, double frequency_hz) {
  const double w = kTwoPi * frequency_hz / s.sample_rate_hz;
  return std::arg(mechanical_resonator(s).response(w) / sensor_model(s).response(w));
}

}  // namespace metrack::dsp
