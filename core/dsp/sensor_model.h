#pragma once
// The resonant ME element as metrack models it
// (docs/dev/architecture.md#sensor-model-and-equalizer; paper 2.2, Table A1):
// normalized response H_s = 10^(G/20) * P(fc, fb, -G), 0 dB at fc and G dB
// (G < 0) far away, and its inverse, the equalizer 1/H_s = 10^(-G/20) * P(fc, fb, +G).
// Both in double precision.
#include "core/dsp/biquad.h"
#include "core/rig.h"

namespace metrack::dsp {

struct SensorResponse {
  double center_frequency_hz = 0.0;
  double bandwidth_hz = 0.0;
  double gain_db = 0.0;  // <= 0
  double sample_rate_hz = 48000.0;

  static SensorResponse of(const Element& e, double sample_rate_hz) {
    return {e.center_frequency_hz, e.bandwidth_hz, e.gain_db, sample_rate_hz};
  }
};

// The element's normalized response H_s as a biquad.
BiquadCoefficients sensor_model(const SensorResponse& s);
// Its exact inverse (the equalizer).
BiquadCoefficients equalizer(const SensorResponse& s);
// |H_s(f)| in closed form.
double sensor_model_magnitude(const SensorResponse& s, double frequency_hz);

}  // namespace metrack::dsp
