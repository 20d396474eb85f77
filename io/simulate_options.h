#pragma once
// The simulated rig's options as `metrack simulate` and the acquisition
// source's simulated rig take them (scenario, speed, seeds, imperfections),
// and the simulator configuration they describe. Below io/jobs and
// io/acquisition so that both use it without one including the other.
#include <cstdint>
#include <string>

#include "core/sim/simulator.h"

namespace metrack::io {

struct SimulateOptions {
  std::string scenario = "gait";  // gait | wand | static
  double speed_m_per_s = 1.0;
  double duration_s = 60.0;
  std::uint64_t seed = 1;
  std::uint64_t rig_seed = 1;
  std::string imperfections = "default";  // default | noise-only | none
  std::string wand_pair = "A0-S0";        // the pair a wand recording moves
  // Write the elements' true carrier_phase_deg into rig.json, as a
  // characterization would have measured them (absolute signs, pose).
  bool rig_phases = false;
  bool resonator_phase = false;  // ideal magnitude with the resonator's phase
  bool motion_artefacts = false;
  bool reference_noise = false;  // 0.3 mm Gaussian on the optical positions
  double reference_rate_hz = 200.0;
  std::string out_dir;
  bool force = false;  // replace existing rig.json / raw.wav / reference.tsv in out_dir
};

// Builds the simulator configuration the options describe (throws on a bad
// scenario, imperfection set or pair name).
sim::SimulationConfig simulation_config(const SimulateOptions& options);

}  // namespace metrack::io
