#include "core/sim/characterization_sim.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/characterization/stimulus.h"
#include "core/dsp/resonator.h"
#include "core/error.h"
#include "core/sim/hardware.h"
#include "core/units.h"

namespace metrack::sim {

namespace {

double magnitude_at(const dsp::SectionPair& h, double f, double fs) {
  return std::abs(h.response(kTwoPi * f / fs));
}

// Peak of |H| near fc: a 0.01 Hz scan, then golden-section search on the
// bracketing interval (|H| is unimodal around a single resonance).
double find_peak_hz(const dsp::SectionPair& h, const dsp::SensorResponse& s) {
  const double fs = s.sample_rate_hz;
  const double span = 3.0 * s.bandwidth_hz + 1.0;
  double best_f = s.center_frequency_hz, best = 0.0;
  for (double f = s.center_frequency_hz - span; f <= s.center_frequency_hz + span; f += 0.01) {
    const double m = magnitude_at(h, f, fs);
    if (m > best) {
      best = m;
      best_f = f;
    }
  }
  double a = best_f - 0.01, b = best_f + 0.01;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - r * (b - a), d = a + r * (b - a);
  for (int i = 0; i < 60; ++i) {
    if (magnitude_at(h, c, fs) > magnitude_at(h, d, fs)) {
      b = d;
    } else {
      a = c;
    }
    c = b - r * (b - a);
    d = a + r * (b - a);
  }
  return 0.5 * (a + b);
}

}  // namespace

std::complex<double> CharacterizationTruth::transfer_v_per_t(double frequency_hz) const {
  return sensitivity_v_per_t *
         normalized_response.response(kTwoPi * frequency_hz / response.sample_rate_hz);
}

double CharacterizationTruth::residual_phase_rad(const dsp::SensorResponse& fitted,
                                                 double frequency_hz) const {
  const double w = kTwoPi * frequency_hz / response.sample_rate_hz;
  return std::arg(normalized_response.response(w) * dsp::equalizer(fitted).response(w));
}

double CharacterizationTruth::equalized_level_db(const dsp::SensorResponse& fitted,
                                                 double s_fitted_v_per_t,
                                                 double frequency_hz) const {
  const double w = kTwoPi * frequency_hz / response.sample_rate_hz;
  return 20.0 *
         std::log10(std::abs(transfer_v_per_t(frequency_hz) * dsp::equalizer(fitted).response(w)) /
                    s_fitted_v_per_t);
}

CharacterizationSim::CharacterizationSim(const CharacterizationScenario& sc)
    : scenario_(sc),
      thermal_rng_(Rng(sc.seed).fork(0x7e41u)),
      electronic_rng_(Rng(sc.seed).fork(0xe1ecu)),
      reference_rng_(Rng(sc.seed).fork(0x4ef0u)) {
  if (!(sc.sensitivity_v_per_t > 0.0) || !(sc.reference_sensitivity_v_per_t > 0.0))
    throw Error("characterization sim: sensitivities must be positive");
  if (!(sc.sensor_full_scale_v > 0.0) || !(sc.reference_full_scale_v > 0.0))
    throw Error("characterization sim: full scales must be positive");
  if (!(sc.element.bandwidth_hz > 0.0) || !(sc.element.gain_db < 0.0))
    throw Error("characterization sim: the element needs a positive bandwidth and a gain < 0 dB");
  dsp::SensorResponse element = sc.element;
  element.sample_rate_hz = sc.sample_rate_hz;

  characterization::StimulusConfig stim;
  stim.sample_rate_hz = sc.sample_rate_hz;
  stim.low_hz = sc.stimulus_low_hz;
  stim.high_hz = sc.stimulus_high_hz;
  stim.rms = sc.drive_rms_v;
  stim.seed = Rng(sc.seed).fork(0x571au).next();
  stimulus_ = std::make_unique<characterization::BandLimitedNoise>(stim);

  truth_.response = element;
  truth_.normalized_response = dsp::mechanical_resonator(element);
  truth_.sensitivity_v_per_t = sc.sensitivity_v_per_t;
  truth_.peak_frequency_hz = find_peak_hz(truth_.normalized_response, element);
  truth_.peak_sensitivity_v_per_t =
      sc.sensitivity_v_per_t *
      magnitude_at(truth_.normalized_response, truth_.peak_frequency_hz, sc.sample_rate_hz);
  truth_.reference_sensitivity_v_per_t = sc.reference_sensitivity_v_per_t;
  truth_.coil_t_per_v = sc.coil_t_per_v;
  truth_.field_rms_t = sc.coil_t_per_v * sc.drive_rms_v;

  // White noise of one-sided density D has per-sample sigma D sqrt(fs/2).
  const double half_band = std::sqrt(0.5 * sc.sample_rate_hz);
  thermal_sigma_t_ = sc.thermal_noise_t_per_rthz * half_band;
  electronic_sigma_v_ = sc.sensitivity_v_per_t * sc.electronic_noise_t_per_rthz * half_band;
  reference_sigma_t_ = sc.reference_noise_t_per_rthz * half_band;
}

CharacterizationSim::~CharacterizationSim() = default;

void CharacterizationSim::render(float* interleaved, std::size_t frames) {
  const CharacterizationScenario& sc = scenario_;
  auto adc = [&](double volts, double full_scale, int channel) {
    const double x = volts / full_scale;
    if (std::abs(x) >= 1.0) ++clipped_[channel];
    return static_cast<float>(std::clamp(x, -1.0, 1.0));
  };
  for (std::size_t i = 0; i < frames; ++i) {
    const double field_t = sc.coil_t_per_v * stimulus_->next();
    // The thermal-mechanical noise acts on the cantilever like a field: it
    // passes through the resonance; the electronic noise is added after it.
    const double mech_in = field_t + thermal_sigma_t_ * thermal_rng_.normal();
    const double me_v =
        sc.sensitivity_v_per_t * resonator_state_.process(truth_.normalized_response, mech_in) +
        electronic_sigma_v_ * electronic_rng_.normal();
    const double ref_v =
        sc.reference_sensitivity_v_per_t * (field_t + reference_sigma_t_ * reference_rng_.normal());
    interleaved[2 * i] = adc(me_v, sc.sensor_full_scale_v, 0);
    interleaved[2 * i + 1] = adc(ref_v, sc.reference_full_scale_v, 1);
  }
}

CharacterizationScenario table_a1_scenario(const std::string& element) {
  const Rig table = default_rig();
  for (const auto& node : table.sensors)
    for (const auto& e : node.elements) {
      const std::string name = node.name + "-" + static_cast<char>(std::toupper(e.axis));
      if (name != element) continue;
      CharacterizationScenario sc;
      sc.sample_rate_hz = table.sample_rate_hz;
      sc.element = {e.center_frequency_hz, e.bandwidth_hz, e.gain_db, table.sample_rate_hz};
      sc.sensitivity_v_per_t = e.sensitivity_v_per_t;
      return sc;
    }
  throw Error("element \"" + element + "\": not in Table A1 (S0-X ... S3-Z)");
}

CharacterizationScenario new_sensor_scenario(std::uint64_t seed) {
  Rng rng(seed);
  CharacterizationScenario sc;
  sc.element = {rng.uniform(7485.0, 7713.0), rng.uniform(8.2, 19.0), rng.uniform(-53.0, -39.0),
                sc.sample_rate_hz};
  sc.sensitivity_v_per_t = std::exp(rng.uniform(std::log(15.7e3), std::log(192.8e3)));
  sc.seed = seed;
  return sc;
}

}  // namespace metrack::sim
