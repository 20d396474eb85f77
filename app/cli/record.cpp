// metrack record: a session (HDF5) from the simulated rig, an audio interface
// or a replay.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli/common.h"
#include "app/cli/lsl_options.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "io/jobs/record.h"
#include "io/lsl/rigid_body.h"

namespace metrack::app {

void add_record(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  struct State {
    io::RecordOptions rec;
    std::string device_spec = "sim";
    int helmholtz_channel = -1;
    double min_free_mb = 64.0;
    double fail_after_s = -1.0;
    bool lsl = false;
    io::LslLiveOptions lsl_options;
    std::string lsl_reference, lsl_map;
  };
  const auto s = std::make_shared<State>();
  auto& rec = s->rec;
  auto* record = app.add_subcommand(
      "record", "Record a session (HDF5) from the simulated rig, an audio interface or a replay");
  record
      ->add_option("--device", s->device_spec,
                   "sim, portaudio[:NAME] or replay:FILE (.h5 session or audio file)")
      ->capture_default_str();
  record->add_option("--host-api", rec.source.host_api, "portaudio: host API (ALSA, JACK, ...)");
  record->add_option("--latency", rec.source.latency_s, "portaudio: suggested latency in seconds")
      ->capture_default_str();
  record->add_option("--helmholtz-output", s->helmholtz_channel,
                     "portaudio: output channel of a Helmholtz coil to drive with 6-9 kHz noise "
                     "(characterization)");
  record
      ->add_option("--helmholtz-noise-rms", rec.source.helmholtz_noise_rms_v,
                   "portaudio: that noise's RMS in volts")
      ->capture_default_str();
  record->add_flag("--coils-on", rec.source.coils_on,
                   "portaudio, with --helmholtz-output: keep driving the rig's coils during the "
                   "sweep (default: off, so that their carriers stay out of the spectra)");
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
      "--no-raw", [&rec](std::int64_t) { rec.raw = false; }, "Do not record the raw samples");
  record->add_flag("--all-channels", rec.all_channels,
                   "Store every input channel of the device (default: channels 0 to the "
                   "highest the rig reads; a Helmholtz sweep stores every one)");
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
  record->add_option("--scenario", rec.source.simulation.scenario, "sim: gait, wand, static or stand (standing still)")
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
  record
      ->add_option("--min-free-mb", s->min_free_mb,
                   "End the recording cleanly when the disk has less than this free")
      ->capture_default_str();
  record
      ->add_option("--sim-fail-after", s->fail_after_s,
                   "sim: the device fails after this many seconds (fault injection)")
      ->group("");

  record->add_flag("--lsl", s->lsl,
                   "Also serve the distances, events and poses as Lab Streaming Layer streams while "
                   "recording (docs/user/lsl.md)");
  record->add_option("--lsl-name", s->lsl_options.names.prefix,
                     "--lsl: stream name prefix (PREFIX-distances, PREFIX-events, PREFIX-poses)")
      ->capture_default_str();
  record
      ->add_option("--lsl-wait", s->lsl_options.wait_for_consumer_s,
                   "--lsl: seconds to wait for a first consumer of the distances before recording")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  add_lsl_network_options(record, s->lsl_options.network);
  record->add_option("--lsl-reference", s->lsl_reference,
                     "Take the optical reference from this LSL motion-capture stream of rigid bodies "
                     "and store it in the session (docs/user/lsl.md#reference-from-motion-capture)");
  record->add_option("--lsl-map", s->lsl_map,
                     "--lsl-reference: rigid bodies to rig nodes, BODY=NODE,... (e.g. RB1=A0,RB2=S0)");

  run.add(record, [s, record]() -> Outcome {
    auto& rec = s->rec;
    if (s->lsl)
      rec.lsl = s->lsl_options;
    else
      for (const char* name : {"--lsl-name", "--lsl-wait", "--lsl-scope", "--lsl-address"}) {
        const bool name_option = std::string(name) == "--lsl-name" || std::string(name) == "--lsl-wait";
        if (record->count(name) > 0 && (name_option || s->lsl_reference.empty()))
          throw Error(std::string(name) + (name_option ? " applies with --lsl" : " applies with --lsl or --lsl-reference"));
      }
    if (!s->lsl_reference.empty()) {
      if (s->lsl_map.empty()) throw Error("--lsl-reference needs --lsl-map BODY=NODE,...");
      lsl::ReferenceInletOptions ref;
      ref.stream_name = s->lsl_reference;
      ref.map = lsl::parse_rigid_body_map(s->lsl_map);
      ref.network = s->lsl_options.network;  // --lsl-scope / --lsl-address reach it too
      ref.max_duration_s = rec.duration_s > 0 ? rec.duration_s + 60.0 : ref.max_duration_s;
      rec.lsl_reference = ref;
    } else if (!s->lsl_map.empty()) {
      throw Error("--lsl-map applies with --lsl-reference");
    }
    io::parse_device_spec(s->device_spec, rec.source);
    // Simulator options with another source would be ignored: refuse them.
    if (rec.source.kind != io::SourceKind::kSimulated)
      for (const char* name :
           {"--scenario", "--speed", "--seed", "--rig-seed", "--imperfections", "--rig-phases"})
        if (record->count(name) > 0)
          throw Error("--device " + s->device_spec + ": " + name + " applies to --device sim");
    if (s->fail_after_s >= 0.0) rec.source.sim_fail_after_s = s->fail_after_s;
    if (s->helmholtz_channel >= 0) rec.source.helmholtz_output_channel = s->helmholtz_channel;
    rec.min_free_bytes = static_cast<std::uint64_t>(std::max(0.0, s->min_free_mb) * 1048576.0);
    // Coil alarms as they happen (and, below, per coil at the end).
    rec.on_alarm = [](const std::string& line) {
      std::fprintf(stderr, "record: %s\n", line.c_str());
    };
    const auto r = io::run_record(rec, [&](const io::EngineStats& st, double t) {
      std::fprintf(stderr, "record: %7.1f s, %lld frames, %lld overruns\n", t,
                   static_cast<long long>(st.frames_in), static_cast<long long>(st.overruns));
      return !interrupt_requested();
    });
    if (!r.created) {  // a file of that name appeared meanwhile: not ours
      std::fprintf(stderr, "metrack: error: %s\n", r.error.c_str());
      return Outcome::kFailed;
    }
    // What the file holds (read back), not what the engine handled.
    std::printf("wrote %s: %lld frames (%.1f s), %lld overruns, %.1f MB; end: %s\n", r.path.c_str(),
                static_cast<long long>(r.frames), r.duration_s,
                static_cast<long long>(r.stats.overruns), r.bytes / 1e6, r.end_reason.c_str());
    if (r.stimulus && r.stimulus->helmholtz_output_channel >= 0)
      std::printf("stimulus: Helmholtz noise %.3g V rms on output %d; the rig's coils %s\n",
                  r.stimulus->helmholtz_noise_rms_v, r.stimulus->helmholtz_output_channel,
                  r.stimulus->coils_driven ? "driven (--coils-on)" : "off");
    // The device's own figures, also stored in the session's /device group.
    std::printf("device: %s\n", r.device.to_string().c_str());
    if (r.device.input_overflows > 0 || r.device.output_underflows > 0)
      std::fprintf(stderr,
                   "warning: the audio host lost blocks during the recording (%llu input "
                   "overflows, %llu output underflows): raise --latency\n",
                   static_cast<unsigned long long>(r.device.input_overflows),
                   static_cast<unsigned long long>(r.device.output_underflows));
    for (const auto& line : r.reference_notes) std::printf("%s\n", line.c_str());
    for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    for (const auto& a : r.coil_alarms) std::fprintf(stderr, "warning: %s\n", a.c_str());
    for (const auto& n : r.lsl_notes) std::fprintf(stderr, "metrack: lsl: %s\n", n.c_str());
    if (r.lsl_dropped > 0)
      std::fprintf(stderr, "warning: lsl: %llu samples not streamed (hand-over queue full); the session has them\n",
                   static_cast<unsigned long long>(r.lsl_dropped));
    if (!r.closed_cleanly) {
      std::fprintf(stderr,
                   "metrack: error: %s was not closed cleanly (%s); it holds what was flushed\n",
                   r.path.c_str(), r.end_reason.c_str());
      return Outcome::kFailed;
    }
    if (r.failed) {
      std::fprintf(stderr,
                   "metrack: error: the recording ended early: %s (%s is complete up to there)\n",
                   r.end_reason.c_str(), r.path.c_str());
      return Outcome::kFailed;
    }
    // A Ctrl-C ends the recording cleanly (the session is complete up to
    // there); the status still says it was interrupted.
    return interrupt_requested() ? Outcome::kInterrupted : Outcome::kOk;
  });
}

}  // namespace metrack::app
