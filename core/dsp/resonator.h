#pragma once
// A physical (mechanical) model of the resonant ME element, used by the
// simulator as the "true" sensor and by the pipeline as a prior for the
// residual phase:
//   H(s) = g [1 + (V0 - 1) R(s)] A(s),
//   R(s) = a (s + eps w0) / (s^2 + a s + w0^2)   resonance, a = w0/Q = 2 pi fb,
//   A(s) = (w0 - s) / (w0 + s)                    first-order allpass,
//   g = 10^(G/20), V0 = 10^(-G/20), eps = kDisplacementShare.
// R is the cantilever's velocity-like band-pass with a small share of the
// displacement (low-pass) response, which tilts the skirts (the peak model's
// are symmetric; with eps = 0.3 about +-0.2 dB 50 Hz out and under 1 dB 250 Hz
// out, so a fitted peak model can still be flat within +-1 dB at every
// carrier); A is the piezo and charge amplifier's pole-zero pair, which puts
// the phase at resonance near -90 deg (-107 deg with eps = 0.3) where the peak
// model has 0. So the peak model
// approximates it in magnitude but not in phase (docs/dev/architecture.md#simulated-rig).
// Discretized by the bilinear transform, prewarped at fc, with the bandwidth
// prewarped so that the digital -3 dB width is fb. Double precision.
#include "core/dsp/biquad.h"
#include "core/dsp/sensor_model.h"

namespace metrack::dsp {

inline constexpr double kDisplacementShare = 0.3;

SectionPair mechanical_resonator(const SensorResponse& s);

// Angle of H_mech(f) / H_s(f): the residual phase an element with these
// parameters would show at `frequency_hz` after its peak-model equalizer.
double mechanical_residual_phase_rad(const SensorResponse& s, double frequency_hz);

}  // namespace metrack::dsp
