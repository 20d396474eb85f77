// metrack: the command line (docs/user/cli.md). Thin: parses arguments, calls the jobs
// in io/jobs that the GUI uses too, prints results; any error becomes one
// message on stderr and a non-zero exit.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stop_token>
#include <thread>

#include <CLI/CLI.hpp>

#include "app/cli_checks.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "io/device/device_list.h"
#include "io/export/bids_export.h"
#include "io/export/clinician_report.h"
#include "io/export/csv_export.h"
#include "io/interrupt_signals.h"
#include "io/jobs/calibrate.h"
#include "io/jobs/characterize.h"
#include "io/jobs/evaluate.h"
#include "io/jobs/export_audio.h"
#include "io/jobs/gait.h"
#include "io/jobs/process.h"
#include "io/jobs/process_batch.h"
#include "io/jobs/record.h"
#include "io/jobs/simulate.h"
#include "io/jobs/study.h"
#include "io/output_file.h"
#include "io/review/annotations.h"
#include "io/session_h5/characterization_session.h"
#include "io/session_h5/session_reader.h"
#include "io/version.h"

#ifdef METRACK_HAVE_REPORT
// The clinician report is drawn with Qt (ui/report): a GUI build only.
#include <QApplication>

#include "ui/report/report_renderer.h"
#endif

namespace {

using metrack::app::plausible;
using metrack::app::seed_value;
using metrack::app::thread_count;
using metrack::app::zero_or_plausible;
namespace range = metrack::range;

std::atomic<bool> g_interrupted{false};

// Ctrl-C, SIGTERM, SIGHUP: the signal handler only sets a flag
// (io/interrupt_signals.h); this thread turns it into the stop request every
// job honours (io/jobs/job.h).
std::stop_source g_stop;
std::jthread watch_interrupt() {
  return std::jthread([](std::stop_token done) {
    while (!done.stop_requested()) {
      if (g_interrupted.load()) g_stop.request_stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
}

// A job's context: the Ctrl-C stop, and progress on stderr about twice a second.
metrack::io::JobContext cli_job(const std::string& what) {
  auto last =
      std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  return {g_stop.get_token(), [what, last](double fraction) {
            const auto now = std::chrono::steady_clock::now();
            if (now - *last > std::chrono::milliseconds(500) || fraction >= 1.0) {
              *last = now;
              std::fprintf(stderr, "%s: %3.0f%%\n", what.c_str(), 100.0 * fraction);
            }
          }};
}

}  // namespace

int main(int argc, char** argv) {
  metrack::io::catch_interrupt_signals(g_interrupted);
  CLI::App app{"metrack: magnetoelectric distance tracking"};
  app.require_subcommand(1);
  // "metrack 0.2.0 (git 365d5d6-dirty)"; without git "metrack 0.2.0" (io/version.h).
  app.set_version_flag("--version", std::string("metrack ") + metrack::io::version_string());

  metrack::io::SimulateOptions sim;
  auto* simulate = app.add_subcommand(
      "simulate", "Simulate a recording: DIR/rig.json, DIR/raw.wav, DIR/reference.tsv");
  simulate->add_option("--scenario", sim.scenario, "gait, wand, static or characterization")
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
  metrack::io::CharacterizationSimOptions csim;
  simulate
      ->add_option("--element", csim.element, "characterization: Table A1 element (S0-X ... S3-Z)")
      ->capture_default_str();
  double fc = 0, fb = 0, gain = 0, sens = 0;
  auto* fc_opt = simulate
                     ->add_option("--fc", fc,
                                  "characterization: resonance frequency (Hz) instead of Table "
                                  "A1's (below the 24 kHz Nyquist frequency)")
                     ->check(plausible(range::kCenterFrequencyHz));
  auto* fb_opt = simulate->add_option("--fb", fb, "characterization: -3 dB bandwidth (Hz)")
                     ->check(plausible(range::kBandwidthHz));
  auto* g_opt =
      simulate->add_option("--gain", gain, "characterization: off-resonance level G (dB, < 0)")
          ->check(plausible(range::kGainDb));
  auto* s_opt = simulate->add_option("--sensitivity", sens, "characterization: sensitivity (V/T)")
                    ->check(plausible(range::kSensitivityVPerT));

  metrack::io::ProcessOptions proc;
  auto* process = app.add_subcommand("process", "Raw audio to distances (TSV)");
  process->add_option("--rig", proc.rig_path, "rig.json (required with --audio)");
  std::vector<std::string> proc_audio, proc_sessions;
  int proc_jobs = 0;
  auto* audio_opt = process->add_option(
      "--audio", proc_audio, "Raw multichannel recording (repeat for several: --out a pattern)");
  auto* session_opt = process->add_option(
      "--session", proc_sessions,
      "An HDF5 session: re-process its raw samples (rig from the session unless --rig; repeat "
      "for several)");
  audio_opt->excludes(session_opt);
  process
      ->add_option("--jobs", proc_jobs,
                   "Several recordings: this many at once (default: one per core)")
      ->check(thread_count(0));
  auto* phases_opt = process->add_option(
      "--phases", proc.phases,
      "Kept for metrack 0.1 scripts (offline or live); changes no output: distances are sign-free "
      "unless calibrated, and a calibration brings its own phases");
  process->add_option("--calibration", proc.calibration_path, "Calibration JSON to apply");
  process
      ->add_option("--out", proc.out_path,
                   "Distances TSV to write; for several recordings a pattern: {stem}, {name}, "
                   "{parent}, {dir} of each input (e.g. results/{parent}.tsv)")
      ->required();
  process->add_option("--pose-out", proc.pose_out_path,
                      "Pose TSV to write: every pair's relative position and orientation (needs "
                      "the rig's carrier_phase_deg); a pattern for several recordings");
  process
      ->add_option("--from", proc.from_s,
                   "Only estimates from this time (s) on; reading starts a pre-roll before it, "
                   "and the rows equal a whole run's")
      ->check(plausible(range::kTimeS));
  process->add_option("--to", proc.to_s, "Only estimates up to this time (s)")
      ->check(plausible(range::kTimeS));
  process->add_option(
      "--estimator", proc.estimator,
      "paper (the paper's estimator) or precise (the carriers fitted with "
      "amplitude slopes, then smoothed zero-phase below 8 Hz before the distance "
      "and the calibration); default: the calibration's, else a session's own, else paper");
  process->add_flag("--force", proc.force, "Replace existing output files");

  metrack::io::CharacterizeOptions chr;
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
  // Required, except for a characterization session (checked below), which
  // brings its channels (0 = ME, 1 = reference) and its setup.
  auto* sensor_ch_opt = characterize->add_option("--sensor-channel", chr.sensor_channel,
                                                 "Channel of the ME element (0-based)");
  auto* reference_ch_opt = characterize->add_option("--reference-channel", chr.reference_channel,
                                                    "Channel of the reference magnetometer");
  double reference_sensitivity = 0.0;
  auto* reference_sens_opt = characterize
                                 ->add_option("--reference-sensitivity", reference_sensitivity,
                                              "Reference magnetometer sensitivity (V/T; default "
                                              "for a characterization session: its "
                                              "setup's)")
                                 ->check(plausible(range::kSensitivityVPerT));
  double sensor_fs = 1.0, reference_fs = 1.0;
  auto* sensor_fs_opt = characterize
                            ->add_option("--sensor-full-scale", sensor_fs,
                                         "Volts of the ME channel at full scale (default: "
                                         "the session rig's input_full_scale_v, else 1)")
                            ->check(plausible(range::kFullScaleV));
  auto* reference_fs_opt =
      characterize
          ->add_option("--reference-full-scale", reference_fs,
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
  std::string chr_operator, chr_notes;
  auto* chr_operator_opt =
      characterize->add_option("--operator", chr_operator, "Operator, stored in --session-out");
  auto* chr_notes_opt =
      characterize->add_option("--notes", chr_notes, "Notes, stored in --session-out");
  characterize->add_flag("--force", chr.force,
                         "Replace existing --out/--rig-out files; update the rig although the fit "
                         "fails the quality gates");

  metrack::io::CalibrateOptions cal;
  auto* calibrate = app.add_subcommand(
      "calibrate", "Train the 27-weight spatial calibration against the optical reference");
  calibrate->add_option("--rig", cal.rig_path,
                        "rig.json (needed for AUDIO:REFERENCE recordings; with --set, checked "
                        "against the set's rig)");
  calibrate->add_option("--train", cal.train,
                        "Training recording SESSION.h5, AUDIO:REFERENCE or RIG:AUDIO:REFERENCE "
                        "(repeat)");
  calibrate->add_option("--validate", cal.validate, "Validation recording, same forms (repeat)");
  calibrate->add_option("--set", cal.set_path,
                        "Retrain a calibration set (--set-out of an earlier run) instead of "
                        "recordings: its training and validation data and element phases");
  calibrate->add_option("--estimator", cal.estimator,
                        "paper or precise: the estimator whose ratios it trains on (stored in "
                        "the calibration, which process then applies with it); default: a "
                        "--set's own, else paper");
  calibrate
      ->add_option("--method", cal.train_options.method,
                   "paper-gd (the paper's gradient descent) or lm (Levenberg-Marquardt)")
      ->capture_default_str();
  calibrate
      ->add_option("--max-distance", cal.train_options.max_distance_m,
                   "Range in metres: samples beyond it are not used")
      ->check(plausible(range::kDistanceM))
      ->capture_default_str();
  calibrate->add_option("--threads", cal.train_options.threads, "Pairs trained in parallel")
      ->check(thread_count())
      ->capture_default_str();
  std::string align = "none";
  calibrate
      ->add_option("--align", align,
                   "Align each reference in time with its audio: none (default), auto, or an "
                   "offset in seconds (a reference sample stamped t is at audio time t + offset)")
      ->capture_default_str();
  calibrate->add_option("--out", cal.out_path, "Calibration JSON to write")->required();
  calibrate->add_option("--set-out", cal.set_out_path,
                        "Calibration set (HDF5, metrack-calibration-set/1) to write: the "
                        "calibration, each recording's id and per-frame training data, the tables");
  calibrate->add_option("--operator", cal.operator_name, "Operator, stored in --set-out");
  calibrate->add_flag("--force", cal.force, "Replace an existing --out or --set-out");

  metrack::io::StudyOptions study_opt;
  auto* study = app.add_subcommand("study", "Reproduce a study of the paper on the simulated rig");
  auto* table1 = study->add_subcommand(
      "table1", "The paper's Table 1: calibration trained on A, B, A and B; validated on A and B");
  study->require_subcommand(1);
  table1
      ->add_option("--seed", study_opt.seed,
                   "Seed of the rig and of every recording (an integer 0 to 2^63-1)")
      ->check(seed_value())
      ->capture_default_str();
  table1->add_option("--method", study_opt.method, "paper-gd or lm")->capture_default_str();
  table1->add_option("--estimator", study_opt.estimator, "paper or precise")->capture_default_str();
  table1
      ->add_option("--duration-scale", study_opt.duration_scale,
                   "Scale the recordings' durations (1 = the paper's)")
      ->capture_default_str();
  table1->add_option("--threads", study_opt.threads, "Recordings simulated in parallel")
      ->check(thread_count())
      ->capture_default_str();

  metrack::io::EvaluateOptions eval;
  auto* devices = app.add_subcommand(
      "devices", "Audio interfaces PortAudio sees, with channels and whether 48 kHz float works");
  metrack::io::DeviceQuery dq;
  devices->add_option("--rate", dq.sample_rate_hz, "Sample rate to check")
      ->check(plausible(range::kSampleRateHz))
      ->capture_default_str();
  devices
      ->add_option("--inputs", dq.input_channels, "Input channels to check (0: all the device has)")
      ->capture_default_str();
  devices
      ->add_option("--outputs", dq.output_channels,
                   "Output channels to check (0: all the device has)")
      ->capture_default_str();

  metrack::io::RecordOptions rec;
  auto* record = app.add_subcommand(
      "record", "Record a session (HDF5) from the simulated rig, an audio interface or a replay");
  std::string device_spec = "sim";
  record
      ->add_option("--device", device_spec,
                   "sim, portaudio[:NAME] or replay:FILE (.h5 session or audio file)")
      ->capture_default_str();
  record->add_option("--host-api", rec.source.host_api, "portaudio: host API (ALSA, JACK, ...)");
  record->add_option("--latency", rec.source.latency_s, "portaudio: suggested latency in seconds")
      ->capture_default_str();
  int helmholtz_channel = -1;
  record->add_option("--helmholtz-output", helmholtz_channel,
                     "portaudio: output channel of a Helmholtz coil to drive with 6-9 kHz noise "
                     "(characterization)");
  record
      ->add_option("--helmholtz-noise-rms", rec.source.helmholtz_noise_rms_v,
                   "portaudio: that noise's RMS in volts")
      ->capture_default_str();
  record->add_option(
      "--rig", rec.source.rig_path,
      "rig.json (sim: the simulated rig's own by default; replay of a session: the session's)");
  record
      ->add_option("--duration", rec.duration_s,
                   "Seconds to record (0: until the source ends or Ctrl-C)")
      ->check(zero_or_plausible(range::kDurationS))
      ->capture_default_str();
  record->add_option("--out", rec.out_path, "Session file to create (never overwritten)")
      ->required();
  record->add_flag(
      "--no-raw", [&](std::int64_t) { rec.raw = false; }, "Do not record the raw samples");
  auto* fast_opt =
      record->add_flag("--fast", rec.source.fast, "sim: as fast as possible instead of real time");
  auto* real_time_opt = record->add_flag("--real-time", rec.source.real_time,
                                         "replay: at 1x instead of as fast as possible");
  fast_opt->excludes(real_time_opt);
  record->add_option("--reference", rec.source.reference_path,
                     "replay of an audio file: its reference TSV");
  record->add_option("--calibration", rec.calibration_path, "Calibration JSON to apply");
  record->add_option("--estimator", rec.estimator,
                     "paper, or precise (the carriers fitted with amplitude slopes, then smoothed "
                     "over frames: every result 53 ms later); stored in the session; default: "
                     "the calibration's, else paper");
  record->add_option("--scenario", rec.source.simulation.scenario, "sim: gait, wand or static")
      ->capture_default_str();
  record->add_option("--speed", rec.source.simulation.speed_m_per_s, "sim: treadmill speed in m/s")
      ->capture_default_str();
  record
      ->add_option("--seed", rec.source.simulation.seed,
                   "sim: motion and noise seed (an integer 0 to 2^63-1)")
      ->check(seed_value())
      ->capture_default_str();
  record
      ->add_option("--rig-seed", rec.source.simulation.rig_seed,
                   "sim: hardware seed (an integer 0 to 2^63-1)")
      ->check(seed_value())
      ->capture_default_str();
  record
      ->add_option("--imperfections", rec.source.simulation.imperfections,
                   "sim: default, noise-only or none")
      ->capture_default_str();
  record->add_flag(
      "--rig-phases", rec.source.simulation.rig_phases,
      "sim: characterized sensors (rig carrier_phase_deg): absolute signs, a pose per pair");
  record->add_option("--subject", rec.metadata.subject, "Subject (metadata)");
  record->add_option("--task", rec.metadata.task, "Task (metadata)");
  record->add_option("--operator", rec.metadata.operator_name, "Operator (metadata)");
  record->add_option("--notes", rec.metadata.notes, "Notes (metadata)");
  double min_free_mb = 64.0;
  record
      ->add_option("--min-free-mb", min_free_mb,
                   "End the recording cleanly when the disk has less than this free")
      ->capture_default_str();
  double fail_after_s = -1.0;
  record
      ->add_option("--sim-fail-after", fail_after_s,
                   "sim: the device fails after this many seconds (fault injection)")
      ->group("");

  metrack::io::ExportAudioOptions exp;
  auto* export_audio = app.add_subcommand(
      "export-audio", "A session's raw samples to an audio file (WAV, W64, RF64, CAF, FLAC)");
  export_audio->add_option("--session", exp.session_path, "HDF5 session with raw samples")
      ->required();
  export_audio
      ->add_option("--out", exp.out_path, "Audio file to write (.wav .w64 .rf64 .caf .flac)")
      ->required();
  export_audio
      ->add_option("--channels", exp.channels,
                   "Input channels to export, in this order (default: all)")
      ->delimiter(',');
  export_audio->add_flag("--force", exp.force, "Replace an existing --out");

  metrack::io::GaitOptions gait;
  std::string gait_json;
  bool gait_force = false;
  double gait_from = std::nan(""), gait_to = std::nan("");
  auto* gait_cmd = app.add_subcommand(
      "gait", "Gait parameters of a session: strides, cadence, step time, ranges, symmetry");
  gait_cmd->add_option("--session", gait.session_path, "HDF5 session of walking")->required();
  gait_cmd->add_option("--left", gait.left_pair,
                       "Left knee pair (thigh-shank), e.g. A1-S0 (default: from the rig's "
                       "placements)");
  gait_cmd->add_option("--right", gait.right_pair, "Right knee pair (default: from the rig)");
  gait_cmd->add_option("--from", gait_from, "Start of the part analysed, session seconds")
      ->check(plausible(range::kTimeS));
  gait_cmd->add_option("--to", gait_to, "End of the part analysed, session seconds")
      ->check(plausible(range::kTimeS));
  gait_cmd->add_flag("--reference", gait.reference,
                     "Analyse the stored reference distances instead of the measured ones");
  gait_cmd->add_option("--json", gait_json, "Write everything (per stride, curves) as JSON");
  gait_cmd->add_flag("--force", gait_force, "Replace an existing --json");

  // The CLI twin of the Review workspace's annotations (docs/user/formats/annotations.md).
  std::string annotate_session, annotate_text, annotate_author;
  double annotate_at = std::nan(""), annotate_duration = 0.0;
  auto* annotate_cmd = app.add_subcommand(
      "annotate",
      "Add a note to a session, or list its notes (kept in SESSION.h5.annotations.json; the "
      "session is never written)");
  annotate_cmd->add_option("--session", annotate_session, "HDF5 session")->required();
  annotate_cmd->add_option("--at", annotate_at, "Session time of the note, s")
      ->check(plausible(range::kTimeS));
  annotate_cmd
      ->add_option("--duration", annotate_duration, "Length of the noted range, s (0: an instant)")
      ->check(zero_or_plausible(range::kDurationS))
      ->capture_default_str();
  annotate_cmd->add_option("--text", annotate_text, "The note (one line)");
  annotate_cmd->add_option("--author", annotate_author, "Who adds it (default: $USER)");

  std::vector<std::string> export_sessions, export_authors;
  std::string export_csv_path, export_gait_csv, export_bids_dir, export_name, export_report;
  std::vector<std::string> export_pairs;
  double export_from = std::nan(""), export_to = std::nan("");
  bool export_force = false;
  auto* export_cmd = app.add_subcommand(
      "export",
      "Sessions for other tools: distances CSV, gait parameters CSV, Motion-BIDS, clinician "
      "report (PDF)");
  export_cmd
      ->add_option("--session", export_sessions,
                   "HDF5 session, or a folder of sessions (--bids; repeat for several)")
      ->required();
  export_cmd->add_option("--csv", export_csv_path, "Distances CSV to write (docs/user/formats/exports.md)");
  export_cmd->add_option("--gait-csv", export_gait_csv, "Gait parameters CSV to write");
  export_cmd->add_option("--bids", export_bids_dir,
                         "Motion-BIDS dataset folder to write (every session into one dataset)");
  export_cmd->add_option("--report", export_report,
                         "Clinician report to write: a PDF of the gait session (docs/user/formats/exports.md)");
  export_cmd->add_option("--pairs", export_pairs, "Pairs of the CSV, in this order (default: all)")
      ->delimiter(',');
  export_cmd->add_option("--from", export_from, "CSV, gait CSV, report: from this session time, s")
      ->check(plausible(range::kTimeS));
  export_cmd->add_option("--to", export_to, "CSV, gait CSV, report: to this session time, s")
      ->check(plausible(range::kTimeS));
  export_cmd->add_option("--name", export_name, "BIDS: the dataset's name");
  export_cmd->add_option("--author", export_authors, "BIDS: an author of the dataset (repeat)");
  export_cmd->add_flag("--force", export_force, "Replace existing output files");

  auto* evaluate = app.add_subcommand(
      "evaluate", "Distances against the optical reference: per-pair MAE, mean and max");
  evaluate->add_option("--rig", eval.rig_path, "rig.json")->required();
  evaluate->add_option("--distances", eval.distances_path, "Distances TSV")->required();
  evaluate->add_option("--reference", eval.reference_path, "Reference TSV")->required();
  evaluate->add_option("--max-distance", eval.max_distance_m, "Range in metres")
      ->check(plausible(range::kDistanceM))
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const std::jthread interrupt_watch = watch_interrupt();

  try {
    if (*simulate && sim.scenario == "characterization") {
      csim.duration_s = sim.duration_s;
      csim.seed = sim.seed;
      csim.out_dir = sim.out_dir;
      if (*fc_opt) csim.center_frequency_hz = fc;
      if (*fb_opt) csim.bandwidth_hz = fb;
      if (*g_opt) csim.gain_db = gain;
      if (*s_opt) csim.sensitivity_v_per_t = sens;
      const auto r = metrack::io::simulate_characterization(csim, cli_job("simulate"));
      if (r.cancelled) {
        std::fprintf(stderr, "metrack: interrupted: nothing written\n");
        return 130;
      }
      std::printf("wrote %s (channel 0: ME element, 1: reference at %.0f V/T), %s\n",
                  r.audio_path.c_str(), r.reference_sensitivity_v_per_t, r.truth_path.c_str());
    } else if (*simulate) {
      const auto r = metrack::io::run_simulate(sim, cli_job("simulate"));
      if (r.cancelled) {
        std::fprintf(stderr, "metrack: interrupted: nothing written\n");
        return 130;
      }
      std::printf("wrote %s, %s (%lld frames), %s\n", r.rig_path.c_str(), r.audio_path.c_str(),
                  static_cast<long long>(r.frames), r.reference_path.c_str());
    } else if (*process) {
      if (*phases_opt)
        std::fprintf(stderr,
                     "note: --phases changes no output of process (distances are sign-free "
                     "unless calibrated, and a calibration applies its own phases)\n");
      const std::vector<std::string>& inputs = proc_audio.empty() ? proc_sessions : proc_audio;
      if (inputs.empty()) throw metrack::Error("process: give --audio or --session");
      if (inputs.size() > 1) {
        // Several recordings: each as alone, --jobs at a time (io/jobs/process_batch.h).
        if (!metrack::io::is_output_pattern(proc.out_path))
          throw metrack::Error("process: --out " + proc.out_path + " for " +
                               std::to_string(inputs.size()) +
                               " recordings: give a pattern, e.g. results/{parent}-{stem}.tsv");
        if (!proc.pose_out_path.empty() && !metrack::io::is_output_pattern(proc.pose_out_path))
          throw metrack::Error("process: --pose-out for several recordings must be a pattern");
        std::vector<metrack::io::ProcessOptions> runs;
        for (const std::string& in : inputs) {
          metrack::io::ProcessOptions o = proc;
          (proc_audio.empty() ? o.session_path : o.audio_path) = in;
          o.out_path = metrack::io::expand_output_pattern(proc.out_path, in);
          if (!proc.pose_out_path.empty())
            o.pose_out_path = metrack::io::expand_output_pattern(proc.pose_out_path, in);
          runs.push_back(std::move(o));
        }
        const auto results = metrack::io::run_process_batch(runs, proc_jobs, cli_job("process"));
        int failed = 0, cancelled = 0;
        for (const auto& b : results) {
          if (b.report.cancelled) {
            ++cancelled;
            continue;
          }
          if (!b.ok) {
            ++failed;
            std::fprintf(stderr, "metrack: error: %s\n", b.error.c_str());
            continue;
          }
          for (const auto& w : b.report.warnings)
            std::fprintf(stderr, "warning: %s: %s\n", b.input.c_str(), w.c_str());
          for (const auto& p : metrack::io::describe_problems(b.report))
            std::fprintf(stderr, "warning: %s: %s\n", b.input.c_str(), p.c_str());
          std::printf("wrote %s: %lld estimates of %zu pairs over %.1f s\n", b.out_path.c_str(),
                      static_cast<long long>(b.report.frames), b.report.pairs.size(),
                      b.report.duration_s);
        }
        if (cancelled > 0) {
          std::fprintf(stderr, "metrack: interrupted: %d recordings not written\n", cancelled);
          return 130;
        }
        if (failed > 0) {
          std::fprintf(stderr, "metrack: %d of %zu recordings failed\n", failed, results.size());
          return 1;
        }
        return 0;
      }
      (proc_audio.empty() ? proc.session_path : proc.audio_path) = inputs.front();
      const auto r = metrack::io::run_process(proc, cli_job("process"));
      for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
      if (r.cancelled) {
        std::fprintf(stderr, "metrack: interrupted: nothing written (%s is as it was)\n",
                     proc.out_path.c_str());
        return 130;
      }
      for (const auto& p : metrack::io::describe_problems(r))
        std::fprintf(stderr, "warning: %s\n", p.c_str());
      std::printf("wrote %s: %lld estimates of %zu pairs over %.1f s\n", proc.out_path.c_str(),
                  static_cast<long long>(r.frames), r.pairs.size(), r.duration_s);
      if (!proc.pose_out_path.empty())
        std::printf("wrote %s: a pose in %lld of the estimates\n", proc.pose_out_path.c_str(),
                    static_cast<long long>(r.pose_frames));
    } else if (*characterize) {
      if (*sensor_fs_opt) chr.sensor_full_scale_v = sensor_fs;
      if (*reference_fs_opt) chr.reference_full_scale_v = reference_fs;
      if (*reference_sens_opt) chr.reference_sensitivity_v_per_t = reference_sensitivity;
      if (*chr_operator_opt) chr.operator_name = chr_operator;
      if (*chr_notes_opt) chr.notes = chr_notes;
      if (!(*sensor_ch_opt && *reference_ch_opt) &&
          !(!chr.session_path.empty() &&
            metrack::io::session_names_its_channels(chr.session_path)))
        throw metrack::Error(
            std::string(*sensor_ch_opt ? "--reference-channel" : "--sensor-channel") +
            " is required (only a characterization session names its channels)");
      const auto r = metrack::io::run_characterize(chr, cli_job("characterize"));
      if (r.cancelled) {
        std::fprintf(stderr, "metrack: interrupted: nothing written\n");
        return 130;
      }
      std::fputs(metrack::io::format_characterization(r).c_str(), stdout);
      if (!chr.out_path.empty()) std::printf("wrote %s\n", chr.out_path.c_str());
      if (!r.session_written.empty())
        std::printf("wrote %s: characterization session, %zu samples of 2 channels\n",
                    r.session_written.c_str(), r.result.frames);
      if (r.update_refused) {
        std::fprintf(stderr,
                     "metrack: error: the fit of %s fails the quality gates above; %s is unchanged "
                     "(--force writes it anyway)\n",
                     chr.element.c_str(), chr.rig_path.c_str());
        return 1;
      }
      if (!r.rig_written.empty())
        std::printf("updated %s: %s%s%s\n", r.rig_written.c_str(), chr.element.c_str(),
                    r.rig_backup.empty() ? "" : "; the previous rig is kept as ",
                    r.rig_backup.c_str());
    } else if (*calibrate) {
      // Ctrl-C stops the descents (the recordings are read whole); each pair
      // keeps its best weights so far and the file is still written.
      cal.align = metrack::io::parse_alignment(align);
      const auto r = metrack::io::run_calibrate(cal, cli_job("calibrate"));
      std::fputs(metrack::io::format_calibrate_report(r).c_str(), stdout);
      std::printf("wrote %s\n", cal.out_path.c_str());
      if (!cal.set_out_path.empty())
        std::printf("wrote %s: the calibration set (what it was trained on)\n",
                    cal.set_out_path.c_str());
      if (r.cancelled) return 130;
    } else if (*table1) {
      const auto r = metrack::io::run_study_table1(study_opt, cli_job("study"));
      if (r.cancelled) {
        std::fprintf(stderr, "metrack: interrupted\n");
        return 130;
      }
      std::fputs(metrack::io::format_table1(r).c_str(), stdout);
    } else if (*devices) {
      std::fputs(metrack::io::format_device_list(metrack::io::list_audio_devices(dq), dq).c_str(),
                 stdout);
    } else if (*record) {
      metrack::io::parse_device_spec(device_spec, rec.source);
      // Simulator options with another source would be ignored: refuse them.
      if (rec.source.kind != metrack::io::SourceKind::kSimulated)
        for (const char* name :
             {"--scenario", "--speed", "--seed", "--rig-seed", "--imperfections", "--rig-phases"})
          if (record->count(name) > 0)
            throw metrack::Error("--device " + device_spec + ": " + name +
                                 " applies to --device sim");
      if (fail_after_s >= 0.0) rec.source.sim_fail_after_s = fail_after_s;
      if (helmholtz_channel >= 0) rec.source.helmholtz_output_channel = helmholtz_channel;
      rec.min_free_bytes = static_cast<std::uint64_t>(std::max(0.0, min_free_mb) * 1048576.0);
      const auto r =
          metrack::io::run_record(rec, [&](const metrack::io::EngineStats& st, double t) {
            std::fprintf(stderr, "record: %7.1f s, %lld frames, %lld overruns\n", t,
                         static_cast<long long>(st.frames_in), static_cast<long long>(st.overruns));
            return !g_interrupted.load();
          });
      if (!r.created) {  // a file of that name appeared meanwhile: not ours
        std::fprintf(stderr, "metrack: error: %s\n", r.error.c_str());
        return 1;
      }
      // What the file holds (read back), not what the engine handled.
      std::printf("wrote %s: %lld frames (%.1f s), %lld overruns, %.1f MB; end: %s\n",
                  r.path.c_str(), static_cast<long long>(r.frames), r.duration_s,
                  static_cast<long long>(r.stats.overruns), r.bytes / 1e6, r.end_reason.c_str());
      for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
      if (!r.closed_cleanly) {
        std::fprintf(stderr,
                     "metrack: error: %s was not closed cleanly (%s); it holds what was flushed\n",
                     r.path.c_str(), r.end_reason.c_str());
        return 1;
      }
      if (r.failed) {
        std::fprintf(stderr,
                     "metrack: error: the recording ended early: %s (%s is complete up to there)\n",
                     r.end_reason.c_str(), r.path.c_str());
        return 1;
      }
      if (g_interrupted.load()) return 130;
    } else if (*export_audio) {
      const auto r = metrack::io::run_export_audio(exp, cli_job("export-audio"));
      if (r.cancelled) {
        std::fprintf(stderr, "metrack: interrupted: nothing written\n");
        return 130;
      }
      std::printf("wrote %s: %d channels, %lld samples (%.1f s) at %.0f Hz\n", r.path.c_str(),
                  r.channels, static_cast<long long>(r.frames), r.frames / r.sample_rate_hz,
                  r.sample_rate_hz);
    } else if (*annotate_cmd) {
      const metrack::io::SessionReader reader(annotate_session);  // a session, or one message
      if (annotate_text.empty() && std::isnan(annotate_at)) {
        const auto notes = metrack::io::read_annotations(annotate_session, reader.created_utc());
        std::printf("%s: %zu annotations (%s)\n", annotate_session.c_str(), notes.size(),
                    metrack::io::annotations_path(annotate_session).c_str());
        for (const auto& a : notes)
          std::printf("%10.3f s  %8.3f s  %s  [%s, %s]\n", a.onset_s, a.duration_s, a.label.c_str(),
                      a.author.empty() ? "-" : a.author.c_str(), a.created_utc.c_str());
      } else {
        if (annotate_text.empty() || std::isnan(annotate_at))
          throw metrack::Error("annotate: give --at and --text (or neither, to list)");
        metrack::io::Annotation a;
        a.onset_s = annotate_at;
        a.duration_s = annotate_duration;
        a.label = annotate_text;
        const char* user = std::getenv("USER");
        a.author = !annotate_author.empty() ? annotate_author : user ? user : "";
        const auto stored =
            metrack::io::append_annotation(annotate_session, reader.created_utc(), a);
        std::printf("annotated %s at %.3f s: %s (in %s)\n", annotate_session.c_str(),
                    stored.onset_s, stored.label.c_str(),
                    metrack::io::annotations_path(annotate_session).c_str());
      }
    } else if (*gait_cmd) {
      if (std::isfinite(gait_from)) gait.from_s = gait_from;
      if (std::isfinite(gait_to)) gait.to_s = gait_to;
      // A bad --json is refused before the session is read.
      std::optional<metrack::io::OutputFile> json_out;
      if (!gait_json.empty())
        json_out.emplace(gait_json, std::vector<std::string>{gait.session_path}, gait_force,
                         metrack::io::FileKind::kJson, "--json");
      const auto r = metrack::io::run_gait(gait);
      std::fputs(metrack::io::format_gait_report(r).c_str(), stdout);
      if (json_out) {
        metrack::io::write_text(*json_out, metrack::io::gait_report_json(r));
        json_out->commit();
        std::printf("wrote %s\n", gait_json.c_str());
      }
    } else if (*export_cmd) {
      if (export_csv_path.empty() && export_gait_csv.empty() && export_bids_dir.empty() &&
          export_report.empty())
        throw metrack::Error("export: give --csv, --gait-csv, --bids or --report");
#ifndef METRACK_HAVE_REPORT
      // Refused before any other export of the run is written.
      if (!export_report.empty()) throw metrack::Error("metrack was built without Qt: no --report");
#endif
      // A folder stands for the sessions in it (.h5, in name order).
      std::vector<std::string> sessions;
      for (const auto& s : export_sessions) {
        if (!std::filesystem::is_directory(s)) {
          sessions.push_back(s);
          continue;
        }
        std::vector<std::string> found;
        for (const auto& e : std::filesystem::directory_iterator(s))
          if (e.path().extension() == ".h5") found.push_back(e.path().string());
        if (found.empty()) throw metrack::Error(s + ": no session (.h5) in this folder");
        std::sort(found.begin(), found.end());
        sessions.insert(sessions.end(), found.begin(), found.end());
      }
      // One recording is one BIDS session: the same file twice (by another
      // path, or through its folder) would become ses-1 and ses-2.
      for (std::size_t i = 0; i < sessions.size(); ++i)
        for (std::size_t j = 0; j < i; ++j) {
          std::error_code ec;
          if (std::filesystem::equivalent(sessions[i], sessions[j], ec))
            throw metrack::Error("export: --session " + sessions[i] + " is " + sessions[j] +
                                 ", given twice: each session is exported once");
        }
      if ((!export_csv_path.empty() || !export_gait_csv.empty() || !export_report.empty()) &&
          sessions.size() != 1)
        throw metrack::Error("export: --csv, --gait-csv and --report take one session (" +
                             std::to_string(sessions.size()) + " given); --bids takes several");
      if (!export_csv_path.empty()) {
        metrack::io::CsvExportOptions o;
        o.session_path = sessions.front();
        o.out_path = export_csv_path;
        o.force = export_force;
        o.pairs = export_pairs;
        if (std::isfinite(export_from)) o.from_s = export_from;
        if (std::isfinite(export_to)) o.to_s = export_to;
        const auto r = metrack::io::export_csv(o);
        for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        std::printf("wrote %s: %lld frames of %zu pairs%s\n", r.path.c_str(),
                    static_cast<long long>(r.rows), r.pairs.size(),
                    r.reference ? ", with the reference and the error" : "");
      }
      if (!export_gait_csv.empty()) {
        metrack::io::GaitOptions g;
        g.session_path = sessions.front();
        if (std::isfinite(export_from)) g.from_s = export_from;
        if (std::isfinite(export_to)) g.to_s = export_to;
        const auto r = metrack::io::run_gait(g);
        const auto table = metrack::io::gait_parameter_table(r);
        metrack::io::write_csv_table(export_gait_csv, table.header, table.rows,
                                     {{g.session_path}, export_force});
        std::printf("wrote %s: %zu gait parameters\n", export_gait_csv.c_str(), table.rows.size());
      }
#ifdef METRACK_HAVE_REPORT
      if (!export_report.empty()) {
        metrack::io::ClinicianReportOptions ro;
        ro.session_path = sessions.front();
        if (std::isfinite(export_from)) ro.from_s = export_from;
        if (std::isfinite(export_to)) ro.to_s = export_to;
        // A refused output costs no reading: the rules before the session.
        metrack::ui::check_report_output(export_report, {ro.session_path}, export_force);
        const auto report = metrack::io::build_clinician_report(ro);
        // QPdfWriter's text needs a QGuiApplication, the plots (QCustomPlot
        // widgets) a QApplication: one for this export only, off screen
        // unless the user asked for a platform, so a headless machine runs it.
        if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
        int qt_argc = 1;
        char* qt_argv[] = {argv[0], nullptr};
        const QApplication qt(qt_argc, qt_argv);
        metrack::ui::write_report_pdf(report, export_report, export_force);
        for (const auto& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        std::printf("wrote %s: %d pages\n", export_report.c_str(),
                    metrack::ui::report_page_count(report));
      }
#endif
      if (!export_bids_dir.empty()) {
        metrack::io::BidsExportOptions o;
        o.out_dir = export_bids_dir;
        o.force = export_force;
        o.dataset_name = export_name;
        o.authors = export_authors;
        // Each session read once: its frames, stride events and annotations.
        std::vector<std::string> notes;
        for (const auto& path : sessions)
          o.sessions.push_back(metrack::io::bids_session_input(path, &notes));
        for (const auto& w : notes) std::fprintf(stderr, "warning: %s\n", w.c_str());
        const auto r = metrack::io::export_bids(o);
        for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        std::printf("wrote %s: Motion-BIDS dataset of %zu sessions, %zu files\n", r.out_dir.c_str(),
                    r.sessions.size(), r.files.size());
      }
    } else if (*evaluate) {
      const auto r = metrack::io::run_evaluate(eval);
      for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
      std::fputs(metrack::io::format_evaluation(r).c_str(), stdout);
    }
  } catch (const std::exception& e) {
    if (g_interrupted.load()) {
      std::fprintf(stderr, "metrack: interrupted: %s\n", e.what());
      return 130;
    }
    std::fprintf(stderr, "metrack: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
