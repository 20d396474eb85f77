#pragma once
// The physics-based simulated rig (docs/dev/architecture.md#simulated-rig): the embedded default
// device and the test oracle. It renders what the audio interface would record, sample by
// sample and in constant memory: every element's field (quasi-static dipole of
// every coil, docs/dev/architecture.md#field-of-a-dipole) through its true response, plus noise,
// mains and the shunt voltages; the truth (node poses) is a closed-form function of time.
// Deterministic: the recording seed draws motion and noise, the rig seed the
// hardware.
//
// Lifecycle: construct (draws hardware, pre-rolls the sensors so that the
// coils have been running before sample 0) -> render() repeatedly. Not thread
// safe.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/dsp/biquad.h"
#include "core/rig.h"
#include "core/sim/hardware.h"
#include "core/sim/motion.h"
#include "core/sim/random.h"
#include "core/units.h"

namespace metrack::sim {

struct SimulationConfig {
  Rig rig = default_rig();
  MotionConfig motion;
  std::uint64_t rig_seed = 1;
  Imperfections imperfections;
  // Write each element's true residual phases into the rig's carrier_phase_deg,
  // as a characterization would have measured them.
  bool rig_carrier_phases = false;
  double preroll_s = 0.5;
  // The first sample render() gives (a run that starts part-way, e.g. an
  // engine that has been running for days); the pre-roll comes before it.
  SampleIndex start_sample = 0;
};

class Simulator {
 public:
  explicit Simulator(SimulationConfig config);

  // The nominal rig (what rig.json holds); its channel count is the recording's.
  const Rig& rig() const { return config_.rig; }
  int channel_count() const { return channels_; }
  const TrueHardware& hardware() const { return hw_; }
  const MotionModel& motion() const { return motion_; }
  SampleIndex position() const { return n_; }

  // Next `frames` samples, interleaved (frames x channel_count), in units of
  // full scale, clipped to [-1, 1] as an ADC would.
  void render(float* interleaved, int frames);

  // Ground truth at time t (seconds after sample 0).
  void node_poses(double t_s, std::vector<NodePose>& actuators,
                  std::vector<NodePose>& sensors) const;
  double true_distance_m(int actuator, int sensor, double t_s) const;

  // Fault injection: scales a coil's current (0 = open coil).
  void set_coil_current_scale(int coil, double scale);

 private:
  void update_chunk_end(SampleIndex n_end);
  std::complex<double> carrier(int coil, SampleIndex n) const;

  SimulationConfig config_;
  TrueHardware hw_;
  MotionModel motion_;
  Rng noise_rng_;
  int channels_ = 0;
  int n_coils_ = 0, n_elements_ = 0;
  double fs_ = 48000.0;
  SampleIndex n_ = 0;  // next sample to render (negative during pre-roll)

  std::vector<double> omega_;         // rad per sample per coil
  std::vector<double> frequency_hz_;  // per coil, as the rig gives it
  std::vector<int> element_channel_, shunt_channel_;
  std::vector<TrueElement> elements_;  // flattened
  std::vector<int> element_sensor_;    // node of each element
  std::vector<TrueCoil> coils_;        // flattened
  std::vector<int> coil_actuator_;
  std::vector<double> coil_scale_;
  std::vector<dsp::SectionPairState> filter_state_;
  // Complex amplitude of each (element, coil) carrier term at the current
  // chunk's start and end (linear in between): C_ej * I_j(t) * exp(j(psi + delta)).
  std::vector<std::complex<double>> amp_start_, amp_end_;
  std::vector<std::complex<double>> shunt_start_, shunt_end_;
  std::vector<std::complex<double>> term_phase_;  // exp(j(psi_j + delta_ej)) per (element, coil)
  std::vector<double> mains_hz_;                  // harmonic frequencies near the carriers
  std::vector<double> mains_phase_;
  std::vector<std::complex<double>> mains_osc_, mains_step_;
  std::vector<double> artefact_start_, artefact_end_;  // envelope per element
  std::vector<NodePose> act_pose_, sen_pose_;
  double thermal_sigma_t_ = 0.0, shunt_sigma_v_ = 0.0;
  std::vector<double> electronic_sigma_v_;
  std::vector<std::complex<double>> osc_, step_;  // carrier oscillators within a chunk
  bool have_chunk_end_ = false;
};

// Writes the true carrier phases into rig.sensors[].elements[].carrier_phase_rad.
void attach_true_carrier_phases(Rig& rig, const TrueHardware& hw);

}  // namespace metrack::sim
