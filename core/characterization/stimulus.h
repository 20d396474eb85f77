#pragma once
// Band-limited Gaussian noise for sensor characterization (paper 2.2: "the
// sensor was excited with band-limited noise in the frequency range of 6 kHz to
// 9 kHz inside of a Helmholtz coil").
//
// Design choice: white Gaussian noise through a Butterworth band-pass (a
// high-pass and a low-pass cascade of biquads, bilinear transform with
// prewarped edges) rather than FFT-domain shaping per block. The IIR keeps a
// handful of state variables, so any number of samples streams in constant
// memory with no block boundaries (FFT shaping needs overlap/crossfade to avoid
// non-stationary seams) and no latency; the Butterworth passband is maximally
// flat, and the -3 dB edges sit exactly at the configured band. The transition
// bands lie far outside the 7.3-7.9 kHz region that characterization uses, and
// the stimulus spectrum needs no precision anyway: the reference magnetometer
// measures the field that the sensor sees.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/dsp/biquad.h"
#include "core/sim/random.h"

namespace metrack::characterization {

struct StimulusConfig {
  double sample_rate_hz = 48000.0;
  double low_hz = 6000.0;   // -3 dB lower band edge
  double high_hz = 9000.0;  // -3 dB upper band edge
  double rms = 1.0;         // RMS of the output, in the caller's unit (e.g. volts to the coil)
  int order = 10;           // Butterworth order of each edge (even): 60 dB/decade per 3 orders
  std::uint64_t seed = 1;
};

class BandLimitedNoise {
 public:
  // Throws metrack::Error for an impossible band, order or RMS.
  explicit BandLimitedNoise(const StimulusConfig& config);

  double next();
  void generate(std::span<double> out);
  void generate(std::span<float> out);

  const StimulusConfig& config() const { return config_; }
  // The band-pass cascade (high-pass sections first), unscaled.
  const std::vector<dsp::BiquadCoefficients>& sections() const { return sections_; }
  // |H(f)| of the shaping filter including the RMS scaling, per unit-variance
  // white input: the output's one-sided ASD is sqrt(2/fs) * this.
  double shaping_magnitude(double frequency_hz) const;

 private:
  StimulusConfig config_;
  std::vector<dsp::BiquadCoefficients> sections_;
  std::vector<dsp::BiquadState> states_;
  double input_sigma_ = 1.0;  // white-noise std that gives the configured RMS
  sim::Rng rng_;
};

// Butterworth sections (bilinear, prewarped): exposed for tests and the simulator.
std::vector<dsp::BiquadCoefficients> butterworth_highpass(int order, double cutoff_hz,
                                                          double sample_rate_hz);
std::vector<dsp::BiquadCoefficients> butterworth_lowpass(int order, double cutoff_hz,
                                                         double sample_rate_hz);

}  // namespace metrack::characterization
