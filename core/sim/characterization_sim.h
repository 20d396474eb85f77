#pragma once
// Simulated characterization run (paper 2.2; docs/dev/architecture.md#characterization):
// band-limited noise (6-9 kHz) drives a Helmholtz coil of known field per volt; one ME element
// and a reference magnetometer sit in its homogeneous field and are recorded
// together on two ADC channels.
//   ME element: the PHYSICAL resonator dsp::mechanical_resonator (not the peak
//     model the fit uses), peak sensitivity S, with thermal-mechanical field
//     noise that passes through the resonance (~7 pT/sqrt(Hz)) and white
//     electronic voltage noise (field-equivalent ~7.1 pT/sqrt(Hz) at resonance,
//     so ~10 pT/sqrt(Hz) in total there, rising off resonance as the gain drops).
//   Reference: flat response, known sensitivity (V/T), white field-equivalent
//     noise (5 pT/sqrt(Hz): the order of an Aichi MI-CB-1DJ magneto-impedance
//     sensor in the kHz range, a few pT/sqrt(Hz)).
// Both channels are scaled by their full scale and clipped at +-1 like an ADC.
// Deterministic per seed, streaming (constant memory for any duration).
#include <complex>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "core/dsp/biquad.h"
#include "core/dsp/sensor_model.h"
#include "core/sim/random.h"

namespace metrack::characterization {
class BandLimitedNoise;
}

namespace metrack::sim {

struct CharacterizationScenario {
  double sample_rate_hz = 48000.0;
  // Parameters of the element's physical resonator and its sensitivity
  // (defaults: Table A1, S0-X).
  dsp::SensorResponse element{7485.8, 8.8, -40.0, 48000.0};
  double sensitivity_v_per_t = 131.9e3;

  double stimulus_low_hz = 6000.0, stimulus_high_hz = 9000.0;
  double drive_rms_v = 0.1;     // stimulus at the coil amplifier input
  double coil_t_per_v = 50e-6;  // Helmholtz coil constant incl. amplifier: 5 uT rms by default

  double thermal_noise_t_per_rthz = 7e-12;
  double electronic_noise_t_per_rthz = 7.1414e-12;  // sqrt(10^2 - 7^2) pT/sqrt(Hz)

  double reference_sensitivity_v_per_t = 2e4;  // 20 mV/uT
  double reference_noise_t_per_rthz = 5e-12;

  double sensor_full_scale_v = 1.0;  // volts at sample value 1.0 (input gain)
  double reference_full_scale_v = 1.0;

  std::uint64_t seed = 1;
};

struct CharacterizationTruth {
  dsp::SensorResponse response;           // the physical resonator's parameters
  dsp::SectionPair normalized_response;   // mechanical_resonator(response)
  double sensitivity_v_per_t = 0.0;       // S (scales the normalized response)
  double peak_frequency_hz = 0.0;         // argmax |normalized_response|
  double peak_sensitivity_v_per_t = 0.0;  // S * max |normalized_response|
  double reference_sensitivity_v_per_t = 0.0;
  double coil_t_per_v = 0.0;
  double field_rms_t = 0.0;  // stimulus field in the coil

  // ME volts per tesla of field at f: S * H(f), complex.
  std::complex<double> transfer_v_per_t(double frequency_hz) const;
  // What characterization should report as the carrier phase for a fitted
  // equalizer: angle of H(f) * Eq(f).
  double residual_phase_rad(const dsp::SensorResponse& fitted, double frequency_hz) const;
  // |S H(f) Eq(f)| / s_fitted in dB: 0 dB is a perfectly flat equalized sensor.
  double equalized_level_db(const dsp::SensorResponse& fitted, double s_fitted_v_per_t,
                            double frequency_hz) const;
};

// The bench scenario of a Table A1 element, "S0-X" ... "S3-Z" (the nominal
// rig's elements, sim::default_rig()). Throws metrack::Error naming the element.
CharacterizationScenario table_a1_scenario(const std::string& element);
// A newly fabricated sensor: fc, fb and G uniform, S log-uniform over the
// ranges Table A1's twelve elements span (fc 7485-7713 Hz, fb 8.2-19 Hz,
// G -53..-39 dB, S 15.7-192.8 kV/T), drawn from `seed`.
CharacterizationScenario new_sensor_scenario(std::uint64_t seed);

class CharacterizationSim {
 public:
  static constexpr int kChannels = 2;  // 0 = ME element, 1 = reference
  // Throws metrack::Error for impossible parameters.
  explicit CharacterizationSim(const CharacterizationScenario& scenario);
  ~CharacterizationSim();
  CharacterizationSim(const CharacterizationSim&) = delete;
  CharacterizationSim& operator=(const CharacterizationSim&) = delete;

  // The next `frames` frames, interleaved (ME, reference), in full-scale units.
  void render(float* interleaved, std::size_t frames);

  const CharacterizationTruth& truth() const { return truth_; }
  const CharacterizationScenario& scenario() const { return scenario_; }
  std::size_t clipped_samples(int channel) const { return clipped_[channel == 0 ? 0 : 1]; }

 private:
  CharacterizationScenario scenario_;
  CharacterizationTruth truth_;
  std::unique_ptr<characterization::BandLimitedNoise> stimulus_;
  dsp::SectionPairState resonator_state_;
  Rng thermal_rng_, electronic_rng_, reference_rng_;
  double thermal_sigma_t_, electronic_sigma_v_, reference_sigma_t_;
  std::size_t clipped_[2] = {0, 0};
};

}  // namespace metrack::sim
