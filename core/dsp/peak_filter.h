#pragma once
// Zoelzer's second-order parametric peak filter (U. Zoelzer, "DAFX - Digital
// Audio Effects", 2nd ed., Wiley 2011, sec. 2.3.2;
// docs/dev/architecture.md#sensor-model-and-equalizer), built on a second-order allpass A(z):
//   H(z) = 1 + (H0/2) [1 - A(z)],  V0 = 10^(G/20), H0 = V0 - 1, d = -cos(2 pi fc/fs)
//   A(z) = (-c + d(1-c) z^-1 + z^-2) / (1 + d(1-c) z^-1 - c z^-2)
//   c = (t-1)/(t+1) for a boost (G >= 0), c = (t-V0)/(t+V0) for a cut, t = tan(pi fb/fs).
// Boost(+G) and cut(-G) with the same fc, fb are exact inverses. Double precision.
#include "core/dsp/biquad.h"

namespace metrack::dsp {

struct PeakFilterParams {
  double center_frequency_hz = 0.0;
  double bandwidth_hz = 0.0;  // -3 dB bandwidth of the boost around fc
  double gain_db = 0.0;       // > 0 boost, < 0 cut
  double sample_rate_hz = 48000.0;
};

BiquadCoefficients peak_filter(const PeakFilterParams& p);

// |H(f)| of peak_filter(p) in closed form (docs/dev/architecture.md#sensor-model-and-equalizer),
// without building the biquad: with Delta = cos(W) - cos(Wc), beta = tan(pi fb/fs),
//   |H_boost|^2 = (Delta^2 + V0^2 beta^2 sin^2 W) / (Delta^2 + beta^2 sin^2 W),
// and a cut of -G is the reciprocal of a boost of +G.
double peak_filter_magnitude(const PeakFilterParams& p, double frequency_hz);

}  // namespace metrack::dsp
