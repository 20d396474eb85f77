#pragma once
// `metrack process` (docs/user/process.md): raw audio + rig -> distances TSV (and, where
// the rig's element phases are absolute, a pose TSV), through the one frame
// engine (core::FramePipeline), in one pass and constant memory.
//
// One pass is enough: an uncalibrated distance is sign-free (it depends on
// |X/I| only), a calibrated pair applies the phases its calibration stores,
// and a pose needs the rig's phases. Element phases learned from the data
// therefore change nothing this job writes
// (docs/dev/decisions/0025-the-phases-option-changes-nothing.md).
//
// Outputs go through io/output_file.h: never onto an input, never over an
// existing file unless forced, complete or not at all (an interrupted run
// writes nothing).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/pipeline.h"
#include "io/jobs/job.h"

namespace metrack::io {

struct ProcessOptions {
  std::string rig_path;
  std::string audio_path;
  // Instead of audio_path: the raw samples of an HDF5 session; rig_path then
  // defaults to the rig stored in the session.
  std::string session_path;
  std::string out_path;          // distances TSV
  std::string pose_out_path;     // optional pose TSV (pairs with rig phases)
  std::string calibration_path;  // optional (metrack-calibration/1)
  bool force = false;            // replace existing outputs
  // Kept for scripts written for metrack 0.1 ("offline" or "live"); it
  // changes none of the outputs (see above).
  std::string phases = "offline";
  // Only the estimates with from_s <= time <= to_s (seconds after the
  // recording's first sample). A start seeks: reading begins a pre-roll
  // before it on the frame grid (core/frame_time.h), and the rows are those
  // a run over the whole recording writes for the same times (the studio's
  // "play from here" starts its replay the same way). Unset = open.
  std::optional<double> from_s, to_s;
  // "paper": the paper's estimator (docs/dev/architecture.md#signal-model). "precise": the ratios
  // of a joint fit of the carriers with amplitude slopes (PipelineOptions::
  // amplitude_slopes), smoothed zero-phase over frames before the magnitude
  // and the calibration (core/estimator/field_smoother.h, 8 Hz; offline
  // only). Empty: the
  // calibration's (it is applied with the estimator it was trained with;
  // another is refused), else paper.
  std::string estimator;
};

struct PairReport {
  std::string name;
  std::int64_t valid = 0;
  std::array<std::int64_t, kInvalidReasonCount> invalid_by_reason{};  // indexed by InvalidReason
  PhaseSource phase_source = PhaseSource::kData;
};

struct ProcessReport {
  std::int64_t frames = 0;  // estimates written (window full)
  std::string estimator;    // the one used ("paper" or "precise")
  double duration_s = 0.0;
  std::vector<PairReport> pairs;
  std::vector<std::int64_t> clipped_frames;    // per input channel
  std::vector<std::int64_t> nonfinite_frames;  // per input channel
  std::vector<std::string> warnings;
  std::int64_t pose_frames = 0;  // estimates with at least one pair's pose
  bool cancelled = false;        // nothing was written
};

ProcessReport run_process(const ProcessOptions& options, const JobContext& job = {});

// Human-readable lines about what went wrong in the data (clipping, NaN,
// silent coils); empty when the recording was clean.
std::vector<std::string> describe_problems(const ProcessReport& report);

}  // namespace metrack::io
