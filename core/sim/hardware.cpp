#include "core/sim/hardware.h"

#include <cmath>

#include "core/dsp/resonator.h"
#include "core/error.h"
#include "core/field.h"
#include "core/sim/random.h"
#include "core/units.h"

namespace metrack::sim {

Imperfections Imperfections::preset(const std::string& name) {
  Imperfections imp;
  if (name == "default") return imp;
  if (name == "noise-only" || name == "none") {
    const bool noise = name == "noise-only";
    imp = Imperfections{};
    imp.axis_tilt = imp.constant_spread = imp.physical_resonator = false;
    imp.channel_delay = imp.current_spread = imp.current_drift = imp.mains = false;
    imp.thermal_noise = imp.electronic_noise = noise;
    return imp;
  }
  throw Error("imperfections \"" + name + "\": expected default, noise-only or none");
}

Rig default_rig() {
  struct Row {
    double fc, fb, g, s_kv_per_t;
  };
  // Table A1 of the paper.
  const Row table[12] = {{7485.8, 8.8, -40, 131.9}, {7514.3, 9.2, -39, 87.1},
                         {7564.0, 19, -41, 108.1},  {7669.1, 9.2, -44, 192.8},
                         {7666.0, 10.4, -44, 161.1}, {7685.4, 9.9, -45, 98.6},
                         {7677.6, 8.2, -53, 38.7},  {7681.1, 10.1, -51, 52.3},
                         {7712.2, 10.9, -51, 15.7}, {7687.0, 13.6, -48, 20.7},
                         {7708.3, 8.5, -53, 28.1},  {7712.9, 16.5, -48, 20.5}};
  const char axes[3] = {'x', 'y', 'z'};
  Rig rig;
  // The paper's 1.2 V rms drive is a 1.70 V peak: the outputs of this rig
  // (the template of docs/user/real-rig.md) reach 2 V, so that the template
  // itself does not clip. A user's interface sets its own value, and a drive
  // above it is refused by name (core/rig.h drive_clipping_problem).
  rig.output_full_scale_v = 2.0;
  const char* act_place[2] = {"right shank", "left shank"};
  for (int a = 0; a < 2; ++a) {
    Actuator act;
    act.name = "A" + std::to_string(a);
    act.placement = act_place[a];
    act.drive_rms_v = 1.2;
    for (int j = 0; j < 3; ++j) {
      Coil c;
      c.axis = axes[j];
      c.frequency_hz = 7425.0 + 50.0 * (3 * a + j);
      c.output_channel = 3 * a + j;
      c.current_channel = 12 + 3 * a + j;
      c.moment_per_ampere_m2 = 0.021;
      act.coils.push_back(c);
    }
    rig.actuators.push_back(act);
  }
  const char* sen_place[4] = {"left thigh", "right thigh", "stand right of treadmill",
                              "stand left of treadmill"};
  for (int s = 0; s < 4; ++s) {
    SensorNode node;
    node.name = "S" + std::to_string(s);
    node.placement = sen_place[s];
    node.kind = s < 2 ? "cube" : "L";
    for (int i = 0; i < 3; ++i) {
      const Row& r = table[3 * s + i];
      Element e;
      e.axis = axes[i];
      e.input_channel = 3 * s + i;
      e.center_frequency_hz = r.fc;
      e.bandwidth_hz = r.fb;
      e.gain_db = r.g;
      e.sensitivity_v_per_t = r.s_kv_per_t * 1e3;
      node.elements.push_back(e);
    }
    rig.sensors.push_back(node);
  }
  return rig;
}

namespace {
Eigen::Vector3d tilted(const Eigen::Vector3d& axis, Rng& rng, double sigma_rad) {
  // A random perpendicular direction, tilted by a Gaussian angle.
  Eigen::Vector3d random(rng.normal(), rng.normal(), rng.normal());
  Eigen::Vector3d perp = random - random.dot(axis) * axis;
  perp.normalize();
  const double angle = rng.normal(0.0, sigma_rad);
  return (std::cos(angle) * axis + std::sin(angle) * perp).normalized();
}
}  // namespace

TrueHardware TrueHardware::draw(const Rig& rig, std::uint64_t rig_seed, const Imperfections& imp) {
  TrueHardware hw;
  Rng rng = Rng(rig_seed).fork(0x4a4du);
  // Draw every random number whether or not its imperfection is on, so that
  // switching one off leaves all the others as they were.
  for (const auto& act : rig.actuators) {
    std::vector<TrueCoil> coils;
    for (std::size_t j = 0; j < act.coils.size(); ++j) {
      TrueCoil c;
      const Eigen::Vector3d nominal = Eigen::Vector3d::Unit(static_cast<int>(j));
      const Eigen::Vector3d tilt = tilted(nominal, rng, deg_to_rad(1.0));
      const double k_spread = rng.normal(0.0, 0.04);
      const double i_spread = rng.normal(0.0, 0.03);
      const double phase = rng.uniform(-kPi, kPi);
      const double drift_depth = rng.uniform(0.005, 0.015);
      const double drift_hz = rng.uniform(1.0 / 600.0, 1.0 / 200.0);
      const double drift_phase = rng.uniform(0.0, kTwoPi);
      const double delay = rng.uniform(-2e-6, 2e-6);
      c.axis = imp.axis_tilt ? tilt : nominal;
      c.moment_per_ampere_m2 =
          act.coils[j].moment_per_ampere_m2 * (imp.constant_spread ? 1.0 + k_spread : 1.0);
      // 1.2 V rms drive into the coil amplifier gives about 480 mA rms (paper 2.1.4).
      c.current_peak_a = 0.48 * std::sqrt(2.0) * (act.drive_rms_v / 1.2) *
                         (imp.current_spread ? 1.0 + i_spread : 1.0);
      c.current_phase_rad = phase;
      if (imp.current_drift) {
        c.drift_depth = drift_depth;
        c.drift_hz = drift_hz;
        c.drift_phase_rad = drift_phase;
      }
      c.shunt_delay_s = imp.channel_delay ? delay : 0.0;
      coils.push_back(c);
    }
    hw.coils.push_back(coils);
  }
  for (const auto& node : rig.sensors) {
    std::vector<TrueElement> elements;
    for (std::size_t i = 0; i < node.elements.size(); ++i) {
      const Element& e = node.elements[i];
      TrueElement t;
      const Eigen::Vector3d nominal = Eigen::Vector3d::Unit(static_cast<int>(i));
      const Eigen::Vector3d tilt = tilted(nominal, rng, deg_to_rad(3.0));
      const double s_spread = rng.normal(0.0, 0.05);
      const double delay = rng.uniform(-2e-6, 2e-6);
      const double mains = rng.uniform(-1.0, 1.0);
      // The characterization behind the rig's (fc, fb) was not perfect, and a
      // cantilever's resonance moves with temperature.
      const double fc_error_hz = rng.normal(0.0, 0.5);
      const double fb_error = rng.normal(0.0, 0.03);
      t.axis = imp.axis_tilt ? tilt : nominal;
      t.sensitivity_v_per_t = e.sensitivity_v_per_t * (imp.constant_spread ? 1.0 + s_spread : 1.0);
      t.nominal = dsp::SensorResponse::of(e, rig.sample_rate_hz);
      dsp::SensorResponse physical = t.nominal;
      physical.center_frequency_hz += fc_error_hz;
      physical.bandwidth_hz *= 1.0 + fb_error;
      t.response = imp.physical_resonator
                       ? dsp::mechanical_resonator(physical)
                       : dsp::SectionPair{dsp::sensor_model(t.nominal), dsp::BiquadCoefficients{}};
      t.delay_s = imp.channel_delay ? delay : 0.0;
      for (const auto& act : rig.actuators)
        for (const auto& c : act.coils)
          t.carrier_phase_shift_rad.push_back(
              imp.resonator_phase && !imp.physical_resonator
                  ? dsp::mechanical_residual_phase_rad(t.nominal, c.frequency_hz)
                  : 0.0);
      t.mains_coupling = imp.mains ? mains : 0.0;
      elements.push_back(t);
    }
    hw.elements.push_back(elements);
  }
  hw.mains_hz = 50.0 + rng.uniform(-0.03, 0.03);
  hw.mains_field_t = imp.mains ? 100e-12 : 0.0;
  hw.thermal_noise_t_per_rthz = imp.thermal_noise ? 7e-12 : 0.0;
  // sqrt(10^2 - 7^2) pT/sqrt(Hz): the total at resonance is 10 pT/sqrt(Hz).
  hw.electronic_noise_t_per_rthz = imp.electronic_noise ? std::sqrt(100.0 - 49.0) * 1e-12 : 0.0;
  hw.shunt_noise_v_per_rthz = imp.electronic_noise ? 50e-9 : 0.0;
  return hw;
}

std::vector<std::vector<std::vector<double>>> true_carrier_phases(const Rig& rig,
                                                                  const TrueHardware& hw) {
  std::vector<std::vector<std::vector<double>>> out;
  for (std::size_t s = 0; s < rig.sensors.size(); ++s) {
    std::vector<std::vector<double>> node;
    for (std::size_t i = 0; i < rig.sensors[s].elements.size(); ++i) {
      const TrueElement& t = hw.elements[s][i];
      const auto eq = dsp::equalizer(t.nominal);
      std::vector<double> phases;
      int k = 0;
      for (std::size_t a = 0; a < rig.actuators.size(); ++a)
        for (std::size_t j = 0; j < rig.actuators[a].coils.size(); ++j, ++k) {
          const double f = rig.actuators[a].coils[j].frequency_hz;
          const double w = kTwoPi * f / rig.sample_rate_hz;
          // Element response after the equalizer, its delay relative to the
          // shunt's, and (resonator_phase mode) the imposed phase.
          const double delay_phase = -kTwoPi * f * (t.delay_s - hw.coils[a][j].shunt_delay_s);
          phases.push_back(wrap_pi(std::arg(t.response.response(w) * eq.response(w)) +
                                         delay_phase + t.carrier_phase_shift_rad[k]));
        }
      node.push_back(phases);
    }
    out.push_back(node);
  }
  return out;
}

}  // namespace metrack::sim
