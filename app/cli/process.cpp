// metrack process: raw audio (or a session's raw samples) to distances, one
// recording or several at once.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/cli/common.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "io/jobs/process.h"
#include "io/jobs/process_batch.h"

namespace metrack::app {
namespace {

struct ProcessState {
  io::ProcessOptions proc;
  std::vector<std::string> audio, sessions;
  int jobs = 0;
};

// Several recordings: each as alone, --jobs at a time (io/jobs/process_batch.h).
Outcome process_several(const ProcessState& s, const std::vector<std::string>& inputs) {
  const io::ProcessOptions& proc = s.proc;
  if (!io::is_output_pattern(proc.out_path))
    throw Error("process: --out " + proc.out_path + " for " + std::to_string(inputs.size()) +
                " recordings: give a pattern, e.g. results/{parent}-{stem}.tsv");
  if (!proc.pose_out_path.empty() && !io::is_output_pattern(proc.pose_out_path))
    throw Error("process: --pose-out for several recordings must be a pattern");
  std::vector<io::ProcessOptions> runs;
  for (const std::string& in : inputs) {
    io::ProcessOptions o = proc;
    (s.audio.empty() ? o.session_path : o.audio_path) = in;
    o.out_path = io::expand_output_pattern(proc.out_path, in);
    if (!proc.pose_out_path.empty())
      o.pose_out_path = io::expand_output_pattern(proc.pose_out_path, in);
    runs.push_back(std::move(o));
  }
  const auto results = io::run_process_batch(runs, s.jobs, cli_job("process"));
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
    for (const auto& p : io::describe_problems(b.report))
      std::fprintf(stderr, "warning: %s: %s\n", b.input.c_str(), p.c_str());
    std::printf("wrote %s: %lld estimates of %zu pairs over %.1f s\n", b.out_path.c_str(),
                static_cast<long long>(b.report.frames), b.report.pairs.size(),
                b.report.duration_s);
  }
  if (cancelled > 0) return interrupted(std::to_string(cancelled) + " recordings not written");
  if (failed > 0) {
    std::fprintf(stderr, "metrack: %d of %zu recordings failed\n", failed, results.size());
    return Outcome::kFailed;
  }
  return Outcome::kOk;
}

}  // namespace

void add_process(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  const auto s = std::make_shared<ProcessState>();
  auto& proc = s->proc;
  auto* process = app.add_subcommand("process", "Raw audio to distances (TSV)");
  process->add_option("--rig", proc.rig_path, "rig.json (required with --audio)");
  auto* audio_opt = process->add_option(
      "--audio", s->audio, "Raw multichannel recording (repeat for several: --out a pattern)");
  auto* session_opt = process->add_option(
      "--session", s->sessions,
      "An HDF5 session: re-process its raw samples (rig from the session unless --rig; repeat "
      "for several)");
  audio_opt->excludes(session_opt);
  process
      ->add_option("--jobs", s->jobs,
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

  run.add(process, [s, phases_opt]() -> Outcome {
    auto& proc = s->proc;
    if (*phases_opt)
      std::fprintf(stderr,
                   "note: --phases changes no output of process (distances are sign-free "
                   "unless calibrated, and a calibration applies its own phases)\n");
    const std::vector<std::string>& inputs = s->audio.empty() ? s->sessions : s->audio;
    if (inputs.empty()) throw Error("process: give --audio or --session");
    if (inputs.size() > 1) return process_several(*s, inputs);
    (s->audio.empty() ? proc.session_path : proc.audio_path) = inputs.front();
    const auto r = io::run_process(proc, cli_job("process"));
    for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    if (r.cancelled) return interrupted("nothing written (" + proc.out_path + " is as it was)");
    for (const auto& p : io::describe_problems(r)) std::fprintf(stderr, "warning: %s\n", p.c_str());
    std::printf("wrote %s: %lld estimates of %zu pairs over %.1f s\n", proc.out_path.c_str(),
                static_cast<long long>(r.frames), r.pairs.size(), r.duration_s);
    if (!proc.pose_out_path.empty())
      std::printf("wrote %s: a pose in %lld of the estimates\n", proc.pose_out_path.c_str(),
                  static_cast<long long>(r.pose_frames));
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
