// metrack characterize: a Helmholtz-coil noise sweep fitted to an element's
// equalizer parameters, sensitivity and carrier phases.
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli/common.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "io/jobs/characterize_job.h"
#include "io/session_h5/characterization_session.h"

namespace metrack::app {

void add_characterize(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  struct State {
    io::CharacterizeOptions chr;
    double reference_sensitivity = 0.0;
    double sensor_fs = 1.0, reference_fs = 1.0;
    std::string operator_name, notes;
  };
  const auto s = std::make_shared<State>();
  auto& chr = s->chr;
  auto* characterize = app.add_subcommand(
      "characterize",
      "Helmholtz-coil noise sweep to equalizer parameters, sensitivity and carrier phases");
  auto* chr_audio = characterize->add_option("--audio", chr.audio_path,
                                             "Sweep recording (ME and reference channels)");
  auto* chr_session =
      characterize->add_option("--session", chr.session_path,
                               "Or an HDF5 session holding the sweep: an acquisition session "
                               "(record --helmholtz-output), or a characterization session "
                               "(--session-out, the studio), refitted with its stored setup");
  chr_audio->excludes(chr_session);
  // Required, except for a characterization session (checked when it runs),
  // which brings its channels (0 = ME, 1 = reference) and its setup.
  auto* sensor_ch_opt = characterize->add_option("--sensor-channel", chr.sensor_channel,
                                                 "Channel of the ME element (0-based)");
  auto* reference_ch_opt = characterize->add_option("--reference-channel", chr.reference_channel,
                                                    "Channel of the reference magnetometer");
  auto* reference_sens_opt = characterize
                                 ->add_option("--reference-sensitivity", s->reference_sensitivity,
                                              "Reference magnetometer sensitivity (V/T; default "
                                              "for a characterization session: its "
                                              "setup's)")
                                 ->check(plausible(range::kSensitivityVPerT));
  auto* sensor_fs_opt = characterize
                            ->add_option("--sensor-full-scale", s->sensor_fs,
                                         "Volts of the ME channel at full scale (default: "
                                         "the session rig's input_full_scale_v, else 1)")
                            ->check(plausible(range::kFullScaleV));
  auto* reference_fs_opt =
      characterize
          ->add_option("--reference-full-scale", s->reference_fs,
                       "Volts of the reference channel at full scale (default as above)")
          ->check(plausible(range::kFullScaleV));
  characterize->add_option("--out", chr.out_path, "Write the parameters as JSON");
  characterize->add_option("--rig", chr.rig_path, "Rig whose carriers to evaluate (and to update)");
  characterize->add_option("--element", chr.element, "Element of the rig, e.g. S0-X");
  characterize->add_flag("--update", chr.update,
                         "Write the parameters into the rig's element if the fit passes the "
                         "quality gates (the old rig is kept as RIG.bak-<time>)");
  characterize->add_option("--rig-out", chr.rig_out_path,
                           "With --update: write the updated rig here instead of in place");
  characterize->add_option("--session-out", chr.session_out_path,
                           "Write a characterization session (.h5): the two channels' raw "
                           "samples, the setup, the spectra and the fit (never replaces a file)");
  auto* operator_opt =
      characterize->add_option("--operator", s->operator_name, "Operator, stored in --session-out");
  auto* notes_opt = characterize->add_option("--notes", s->notes, "Notes, stored in --session-out");
  characterize->add_flag("--force", chr.force,
                         "Replace existing --out/--rig-out files; update the rig although the fit "
                         "fails the quality gates");

  run.add(characterize, [=]() -> Outcome {
    auto& chr = s->chr;
    if (*sensor_fs_opt) chr.sensor_full_scale_v = s->sensor_fs;
    if (*reference_fs_opt) chr.reference_full_scale_v = s->reference_fs;
    if (*reference_sens_opt) chr.reference_sensitivity_v_per_t = s->reference_sensitivity;
    if (*operator_opt) chr.operator_name = s->operator_name;
    if (*notes_opt) chr.notes = s->notes;
    if (!(*sensor_ch_opt && *reference_ch_opt) &&
        !(!chr.session_path.empty() && io::session_names_its_channels(chr.session_path)))
      throw Error(std::string(*sensor_ch_opt ? "--reference-channel" : "--sensor-channel") +
                  " is required (only a characterization session names its channels)");
    const auto r = io::run_characterize(chr, cli_job("characterize"));
    if (r.cancelled) return interrupted("nothing written");
    std::fputs(io::format_characterization(r).c_str(), stdout);
    if (!chr.out_path.empty()) std::printf("wrote %s\n", chr.out_path.c_str());
    if (!r.session_written.empty())
      std::printf("wrote %s: characterization session, %zu samples of 2 channels\n",
                  r.session_written.c_str(), r.result.frames);
    if (r.update_refused) {
      std::fprintf(stderr,
                   "metrack: error: the fit of %s fails the quality gates above; %s is unchanged "
                   "(--force writes it anyway)\n",
                   chr.element.c_str(), chr.rig_path.c_str());
      return Outcome::kFailed;
    }
    if (!r.rig_written.empty())
      std::printf("updated %s: %s%s%s\n", r.rig_written.c_str(), chr.element.c_str(),
                  r.rig_backup.empty() ? "" : "; the previous rig is kept as ",
                  r.rig_backup.c_str());
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
