#pragma once
// The simulated rig's hardware (docs/dev/architecture.md#simulated-rig): the nominal rig that is
// written to rig.json, and the "true" hardware behind it, drawn from a rig seed apart from
// the recording seed so that many recordings share one physical rig.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/dsp/biquad.h"
#include "core/dsp/sensor_model.h"
#include "core/rig.h"

namespace metrack::sim {

// Each imperfection can be switched off on its own.
struct Imperfections {
  bool axis_tilt = true;           // element axis tilt, array non-orthogonality, coil tilt
  bool constant_spread = true;     // true K and S differ from the nominal rig by a few percent
  // Sensor = mechanical resonator, not the peak model, and its (fc, fb) off the
  // rig's by sigma 0.5 Hz and 3 % (characterization error, temperature).
  bool physical_resonator = true;
  // Ideal (peak-model) magnitude with the mechanical resonator's phase at every
  // carrier; used where physical_resonator is off to show that phases alone
  // cost nothing.
  bool resonator_phase = false;
  bool channel_delay = true;       // per-channel delays of a few microseconds
  bool thermal_noise = true;       // ~7 pT/sqrt(Hz) field-equivalent, through the resonance
  bool electronic_noise = true;    // to ~10 pT/sqrt(Hz) total at resonance, rising off it
  bool current_spread = true;      // coil currents differ by a few percent
  bool current_drift = true;       // and drift slowly (heating)
  bool mains = true;               // mains harmonics near the carriers
  bool motion_artefacts = false;   // optional: bursts on body-worn sensors at heel strike
  bool reference_noise = false;    // optional: sub-millimetre noise on the optical reference

  // "default", "noise-only" (ideal hardware with noise), "none" (ideal, noiseless).
  static Imperfections preset(const std::string& name);  // throws metrack::Error
};

// Nominal rig of the paper's setup: A0/A1 with coils at 7425..7675 Hz,
// S0..S3 with the equalizer parameters of Table A1; elements on inputs 0..11,
// shunts on 12..17, coils on outputs 0..5.
Rig default_rig();

struct TrueCoil {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // in the actuator frame
  double moment_per_ampere_m2 = 0.021;
  double current_peak_a = 0.6788;  // 480 mA rms
  double current_phase_rad = 0.0;
  double drift_depth = 0.0, drift_hz = 0.0, drift_phase_rad = 0.0;
  double shunt_delay_s = 0.0;
};

struct TrueElement {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // in the sensor node frame
  double sensitivity_v_per_t = 1e5;
  dsp::SectionPair response;  // the true normalized response (about 0 dB at resonance)
  dsp::SensorResponse nominal;
  double delay_s = 0.0;
  std::vector<double> carrier_phase_shift_rad;  // resonator_phase mode, one per coil
  double mains_coupling = 0.0;  // projection of the ambient mains field on this axis
};

struct TrueHardware {
  std::vector<std::vector<TrueCoil>> coils;       // [actuator][coil]
  std::vector<std::vector<TrueElement>> elements;  // [sensor][element]
  double mains_hz = 50.0;
  double mains_field_t = 0.0;  // per harmonic near the carriers
  double thermal_noise_t_per_rthz = 0.0;
  double electronic_noise_t_per_rthz = 0.0;  // field-equivalent at resonance
  double shunt_noise_v_per_rthz = 0.0;

  static TrueHardware draw(const Rig& rig, std::uint64_t rig_seed, const Imperfections& imp);
};

// The residual phase each element truly has at each coil's carrier after its
// nominal equalizer, as characterization would measure it (the rig's
// carrier_phase_deg, in radians): what a rig file may carry.
std::vector<std::vector<std::vector<double>>> true_carrier_phases(const Rig& rig,
                                                                  const TrueHardware& hw);

}  // namespace metrack::sim
