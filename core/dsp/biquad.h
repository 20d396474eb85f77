#pragma once
// Second-order IIR section in transposed direct form II, double precision.
// Coefficients are normalized (a0 = 1). Setup (coefficients) is apart from the
// per-sample state so one design can serve many channels.
#include <complex>

namespace metrack::dsp {

struct BiquadCoefficients {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0;
  double a1 = 0.0, a2 = 0.0;

  // Frequency response at normalized angular frequency omega = 2*pi*f/fs.
  std::complex<double> response(double omega) const;
  // Cascade (product) of two sections is a 4th-order filter; this one scales.
  BiquadCoefficients scaled(double gain) const;
};

// Two sections in cascade (the physical resonator model is third order).
// A first-order section is a biquad with b2 = a2 = 0; the identity has b0 = 1.
struct SectionPair {
  BiquadCoefficients first, second;
  std::complex<double> response(double omega) const {
    return first.response(omega) * second.response(omega);
  }
};

struct BiquadState {
  double s1 = 0.0, s2 = 0.0;

  double process(const BiquadCoefficients& c, double x) {
    const double y = c.b0 * x + s1;
    s1 = c.b1 * x - c.a1 * y + s2;
    s2 = c.b2 * x - c.a2 * y;
    return y;
  }
  void reset() { s1 = s2 = 0.0; }
};

struct SectionPairState {
  BiquadState a, b;
  double process(const SectionPair& c, double x) { return b.process(c.second, a.process(c.first, x)); }
};

}  // namespace metrack::dsp
