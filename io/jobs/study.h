#pragma once
// `metrack study table1` (docs/user/calibrate.md): the paper's protocol (section 3.1) on the
// simulated rig, and its Table 1. One physical rig (rig seed); Scenario A:
// a wand recording per pair for training (120 s) and one for validation
// (60 s); Scenario B: five subjects (own body size and placements, from their
// seeds) walking at 0.5 and 1.0 m/s for 120 s each, subjects 1-2 for
// training and 3-5 for validation. Rows: no training, trained on A, on B, on A
// and B, and the noise-only floor (the validation recordings simulated again
// with the same motion and noise on ideal hardware: what no calibration can
// remove). Columns: mean and max MAE on the A and B validation recordings
// (A: each wand recording's own pair; B: every pair).
#include <cstdint>
#include <string>
#include <vector>

#include "io/jobs/calibrate.h"
#include "io/jobs/job.h"

namespace metrack::io {

struct StudyOptions {
  std::uint64_t seed = 1;
  double duration_scale = 1.0;  // < 1 for quick runs (tests)
  std::string method = "paper-gd";
  std::string estimator = "paper";  // apply_estimator on every recording
  int threads = 2;
};

struct StudyRow {
  std::string label;
  MaeSummary a, b;
  double paper_a_mean_cm = 0, paper_a_max_cm = 0, paper_b_mean_cm = 0, paper_b_max_cm = 0;
  bool has_paper = false;
};

struct StudyReport {
  std::vector<StudyRow> rows;  // no training, A, B, A and B, noise only
  std::string estimator = "paper";
  double simulated_audio_s = 0.0;
  double seconds = 0.0;
  bool cancelled = false;  // stopped: no rows
};

StudyReport run_study_table1(const StudyOptions& options, const JobContext& job = {});
std::string format_table1(const StudyReport& report);

}  // namespace metrack::io
