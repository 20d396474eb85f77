// metrack simulate: a recording of the simulated rig, or a characterization
// sweep of one element.
#include <cstdio>
#include <memory>

#include "app/cli/common.h"
#include "core/plausible_range.h"
#include "io/jobs/characterize_job.h"
#include "io/jobs/simulate.h"

namespace metrack::app {

void add_simulate(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  struct State {
    io::SimulateOptions sim;
    io::CharacterizationSimOptions csim;
    double fc = 0, fb = 0, gain = 0, sens = 0;
  };
  const auto s = std::make_shared<State>();
  auto& sim = s->sim;
  auto& csim = s->csim;
  auto* simulate = app.add_subcommand(
      "simulate", "Simulate a recording: DIR/rig.json, DIR/raw.wav, DIR/reference.tsv");
  simulate
      ->add_option("--scenario", sim.scenario,
                   "gait, wand, static (a still rig), stand (standing still: a static trial) or "
                   "characterization")
      ->capture_default_str();
  simulate->add_option("--speed", sim.speed_m_per_s, "Treadmill speed in m/s (gait)")
      ->capture_default_str();
  simulate->add_option("--duration", sim.duration_s, "Seconds to record")
      ->check(plausible(range::kDurationS))
      ->capture_default_str();
  simulate
      ->add_option("--seed", sim.seed,
                   "Recording seed: motion, subject and noise (an integer 0 to 2^63-1)")
      ->check(seed_value())
      ->capture_default_str();
  simulate
      ->add_option("--rig-seed", sim.rig_seed,
                   "Hardware seed: tilts, constants, responses (an integer 0 to 2^63-1)")
      ->check(seed_value())
      ->capture_default_str();
  simulate->add_option("--imperfections", sim.imperfections, "default, noise-only or none")
      ->capture_default_str();
  simulate->add_option("--pair", sim.wand_pair, "The pair a wand recording moves")
      ->capture_default_str();
  simulate->add_flag(
      "--rig-phases", sim.rig_phases,
      "Write the elements' carrier_phase_deg into rig.json (as characterization measures them)");
  simulate->add_flag("--resonator-phase", sim.resonator_phase,
                     "Ideal sensors keep the mechanical resonator's phase");
  simulate->add_flag("--motion-artefacts", sim.motion_artefacts,
                     "Heel-strike artefacts on body-worn sensors");
  simulate->add_flag("--reference-noise", sim.reference_noise,
                     "0.3 mm noise on the optical reference");
  simulate->add_option("--out", sim.out_dir, "Output folder (created if missing)")->required();
  simulate->add_flag("--force", sim.force, "Replace files of an earlier run in the output folder");
  simulate
      ->add_option("--element", csim.element, "characterization: Table A1 element (S0-X ... S3-Z)")
      ->capture_default_str();
  auto* fc_opt = simulate
                     ->add_option("--fc", s->fc,
                                  "characterization: resonance frequency (Hz) instead of Table "
                                  "A1's (below the 24 kHz Nyquist frequency)")
                     ->check(plausible(range::kCenterFrequencyHz));
  auto* fb_opt = simulate->add_option("--fb", s->fb, "characterization: -3 dB bandwidth (Hz)")
                     ->check(plausible(range::kBandwidthHz));
  auto* g_opt =
      simulate->add_option("--gain", s->gain, "characterization: off-resonance level G (dB, < 0)")
          ->check(plausible(range::kGainDb));
  auto* s_opt =
      simulate->add_option("--sensitivity", s->sens, "characterization: sensitivity (V/T)")
          ->check(plausible(range::kSensitivityVPerT));

  run.add(simulate, [s, fc_opt, fb_opt, g_opt, s_opt]() -> Outcome {
    auto& sim = s->sim;
    if (sim.scenario == "characterization") {
      auto& csim = s->csim;
      csim.duration_s = sim.duration_s;
      csim.seed = sim.seed;
      csim.out_dir = sim.out_dir;
      if (*fc_opt) csim.center_frequency_hz = s->fc;
      if (*fb_opt) csim.bandwidth_hz = s->fb;
      if (*g_opt) csim.gain_db = s->gain;
      if (*s_opt) csim.sensitivity_v_per_t = s->sens;
      const auto r = io::simulate_characterization(csim, cli_job("simulate"));
      if (r.cancelled) return interrupted("nothing written");
      std::printf("wrote %s (channel 0: ME element, 1: reference at %.0f V/T), %s\n",
                  r.audio_path.c_str(), r.reference_sensitivity_v_per_t, r.truth_path.c_str());
      return Outcome::kOk;
    }
    const auto r = io::run_simulate(sim, cli_job("simulate"));
    if (r.cancelled) return interrupted("nothing written");
    std::printf("wrote %s, %s (%lld frames), %s\n", r.rig_path.c_str(), r.audio_path.c_str(),
                static_cast<long long>(r.frames), r.reference_path.c_str());
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
