#include "core/dsp/biquad.h"

namespace metrack::dsp {

std::complex<double> BiquadCoefficients::response(double omega) const {
  const std::complex<double> z1 = std::polar(1.0, -omega);  // z^-1
  const std::complex<double> z2 = z1 * z1;
  return (b0 + b1 * z1 + b2 * z2) / (1.0 + a1 * z1 + a2 * z2);
}

BiquadCoefficients BiquadCoefficients::scaled(double gain) const {
  BiquadCoefficients c = *this;
  c.b0 *= gain;
  c.b1 *= gain;
  c.b2 *= gain;
  return c;
}

}  // namespace metrack::dsp
