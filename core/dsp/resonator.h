#pragma once
// A physical (mechanical) model of the resonant ME element, used by the
// simulator as the "true" sensor and by the pipeline as a prior for the
// residual phase. The cantilever's displacement responds to force as a
// second-order low-pass with phase -90 deg at resonance; the charge amplifier
// adds a flat feed-through at the off-resonance level G (< 0 dB):
//   H(s) = g [1 + (V0 - 1) D(s)],  D(s) = (w0 a) / (s^2 + a s + w0^2),  a = w0/Q,
//   g = 10^(G/20), V0 = 10^(-G/20), so D(j w0) = -j and |H(j w0)| ~ 1 (0 dB).
// Its magnitude is close to the peak model's (DESIGN 3) but not equal (about
// +-1 dB 50 Hz from resonance) and its phase is not the peak model's: exactly
// the imperfection the calibration and the phase handling must face.
// Discretized by the bilinear transform, prewarped at fc, with the bandwidth
// prewarped so that the digital -3 dB width is fb.
#include "core/dsp/biquad.h"
#include "core/dsp/sensor_model.h"

namespace metrack::dsp {

BiquadCoefficients mechanical_resonator(const SensorResponse& s);

// Angle of H_mech(f) / H_s(f): the residual phase an element with these
// parameters would show at `frequency_hz` after its peak-model equalizer.
double mechanical_residual_phase_rad(const SensorResponse& s, double frequency_hz);

}  // namespace metrack::dsp
