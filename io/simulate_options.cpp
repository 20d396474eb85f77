#include "io/simulate_options.h"

#include <string>

#include "core/error.h"

namespace metrack::io {

sim::SimulationConfig simulation_config(const SimulateOptions& o) {
  sim::SimulationConfig c;
  c.motion.scenario = sim::parse_scenario(o.scenario);
  c.motion.speed_m_per_s = o.speed_m_per_s;
  c.motion.seed = o.seed;
  c.rig_seed = o.rig_seed;
  c.imperfections = sim::Imperfections::preset(o.imperfections);
  c.imperfections.motion_artefacts = o.motion_artefacts;
  c.imperfections.reference_noise = o.reference_noise;
  c.imperfections.resonator_phase = o.resonator_phase;
  c.rig_carrier_phases = o.rig_phases;
  if (!(o.speed_m_per_s >= 0.0 && o.speed_m_per_s <= 2.0))
    throw Error("--speed " + std::to_string(o.speed_m_per_s) + ": expected 0 to 2 m/s");
  // Pair name -> indices in the default rig.
  const auto dash = o.wand_pair.find('-');
  bool found = false;
  if (dash != std::string::npos)
    for (std::size_t a = 0; a < c.rig.actuators.size(); ++a)
      for (std::size_t s = 0; s < c.rig.sensors.size(); ++s)
        if (c.rig.pair_name(static_cast<int>(a), static_cast<int>(s)) == o.wand_pair) {
          c.motion.wand_actuator = static_cast<int>(a);
          c.motion.wand_sensor = static_cast<int>(s);
          found = true;
        }
  if (!found) throw Error("--pair " + o.wand_pair + ": not a pair of the rig (A0-S0 ... A1-S3)");
  return c;
}

}  // namespace metrack::io
