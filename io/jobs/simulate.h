#pragma once
// `metrack simulate` (docs/user/cli.md): writes DIR/rig.json, DIR/raw.wav and
// DIR/reference.tsv from the simulated rig, streaming, in constant memory.
#include <cstdint>
#include <string>

#include "io/jobs/job.h"
#include "io/simulate_options.h"

namespace metrack::io {

struct SimulateResult {
  std::string rig_path, audio_path, reference_path;
  std::int64_t frames = 0;
  bool cancelled = false;  // nothing written
};

SimulateResult run_simulate(const SimulateOptions& options, const JobContext& job = {});

}  // namespace metrack::io
