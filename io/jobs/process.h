#pragma once
// `metrack process` (DESIGN 6): raw audio + rig -> distances TSV, through the
// one frame engine (core::FramePipeline). Where a pair's element phases must
// come from the data, the recording is read twice: pass 1 learns phi over the
// whole recording (DESIGN 2 step 3: "offline over the whole recording"),
// pass 2 applies it. Constant memory either way.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/pipeline.h"
#include "io/jobs/progress.h"

namespace metrack::io {

struct ProcessOptions {
  std::string rig_path;
  std::string audio_path;
  // Instead of audio_path: the raw samples of an HDF5 session; rig_path then
  // defaults to the rig stored in the session.
  std::string session_path;
  std::string out_path;           // distances TSV
  std::string calibration_path;   // optional (metrack-calibration/1)
  // Where element phases come from the data: "offline" learns them over the
  // whole recording first (two passes, the best estimate); "live" learns and
  // holds them as acquisition does (one pass): a session re-processed "live"
  // gives the distances it recorded, bit for bit.
  std::string phases = "offline";
};

struct PairReport {
  std::string name;
  std::int64_t valid = 0;
  std::array<std::int64_t, 6> invalid_by_reason{};  // indexed by InvalidReason
  PhaseSource phase_source = PhaseSource::kData;
};

struct ProcessReport {
  std::int64_t frames = 0;     // estimates written (window full)
  double duration_s = 0.0;
  std::vector<PairReport> pairs;
  std::vector<std::int64_t> clipped_frames;    // per input channel
  std::vector<std::int64_t> nonfinite_frames;  // per input channel
  std::vector<std::string> warnings;
  int passes = 0;
  bool cancelled = false;
};

ProcessReport run_process(const ProcessOptions& options, const Progress& progress = {});

// Human-readable lines about what went wrong in the data (clipping, NaN,
// silent coils); empty when the recording was clean.
std::vector<std::string> describe_problems(const ProcessReport& report);

}  // namespace metrack::io
