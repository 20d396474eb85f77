#pragma once
// `metrack process` over many recordings (docs/user/process.md): each one exactly as
// run_process() does it alone, `jobs` of them at a time (one worker per core
// by default), so that a study's batch uses the machine. Each recording's DSP
// is independent (its own reader, pipeline and output), so the results are
// byte for byte those of one-at-a-time runs.
//
// Outputs are named by a pattern (expand_output_pattern) and are checked all
// before any work: two recordings that would write the same file, or a file
// that is one of the inputs, are refused. One recording that fails (a
// damaged file, a rig mismatch) does not stop the others; its error is in its
// result. A stop request (Ctrl-C) cancels every run still going: none of them
// writes anything (io/output_file.h).
#include <string>
#include <vector>

#include "io/jobs/job.h"
#include "io/jobs/process.h"

namespace metrack::io {

// An output name for `input` from a pattern: "{stem}" = the input's file
// name without its extension, "{name}" = with it, "{parent}" = the name of
// its folder, "{dir}" = its folder ("." for none). "results/{parent}.tsv",
// "{dir}/distances.tsv". Throws metrack::Error for an unknown "{...}".
std::string expand_output_pattern(const std::string& pattern, const std::string& input);
// Whether `pattern` holds one of the placeholders above.
bool is_output_pattern(const std::string& pattern);

struct ProcessBatchResult {
  std::string input;     // the audio file or session
  std::string out_path;  // distances TSV written (or that would have been)
  bool ok = false;
  std::string error;  // why not, when !ok and not cancelled
  ProcessReport report;
};

// The runs in the given order; `jobs` <= 0 = one per core. Throws
// metrack::Error before any work for outputs that collide or replace an
// input; otherwise returns one result per run (in the given order).
std::vector<ProcessBatchResult> run_process_batch(const std::vector<ProcessOptions>& runs, int jobs,
                                                  const JobContext& job = {});

}  // namespace metrack::io
