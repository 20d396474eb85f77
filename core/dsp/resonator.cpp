#include "core/dsp/resonator.h"

#include <cmath>
#include <complex>

#include "core/units.h"

namespace metrack::dsp {

SectionPair mechanical_resonator(const SensorResponse& s) {
  const double fs = s.sample_rate_hz;
  const double w0 = kTwoPi * s.center_frequency_hz;
  const double x = w0 / (2.0 * fs);
  const double k = w0 / std::tan(x);  // bilinear constant prewarped at w0
  // Local slope of the bilinear frequency map at w0: widen the analog
  // bandwidth so that the digital one is fb.
  const double warp = x / (std::sin(x) * std::cos(x));
  const double a = kTwoPi * s.bandwidth_hz * warp;
  const double g = db_to_amplitude(s.gain_db);
  const double v0 = db_to_amplitude(-s.gain_db);
  // g [s^2 + a s + w0^2 + (V0 - 1) a (s + eps w0)] / (s^2 + a s + w0^2)
  const double n2 = 1.0, n1 = a * v0, n0 = w0 * w0 + (v0 - 1.0) * a * kDisplacementShare * w0;
  const double d2 = 1.0, d1 = a, d0 = w0 * w0;
  const double a0 = d2 * k * k + d1 * k + d0;
  SectionPair p;
  p.first.b0 = g * (n2 * k * k + n1 * k + n0) / a0;
  p.first.b1 = g * (-2.0 * n2 * k * k + 2.0 * n0) / a0;
  p.first.b2 = g * (n2 * k * k - n1 * k + n0) / a0;
  p.first.a1 = (-2.0 * d2 * k * k + 2.0 * d0) / a0;
  p.first.a2 = (d2 * k * k - d1 * k + d0) / a0;
  // (w0 - s) / (w0 + s): exactly -90 deg at w0 after prewarping.
  p.second.b0 = (w0 - k) / (w0 + k);
  p.second.b1 = 1.0;
  p.second.b2 = 0.0;
  p.second.a1 = (w0 - k) / (w0 + k);
  p.second.a2 = 0.0;
  return p;
}

double mechanical_residual_phase_rad(const SensorResponse& s, double frequency_hz) {
  const double w = kTwoPi * frequency_hz / s.sample_rate_hz;
  return std::arg(mechanical_resonator(s).response(w) / sensor_model(s).response(w));
}

}  // namespace metrack::dsp
