// metrack study: the paper's studies reproduced on the simulated rig.
#include <cstdio>
#include <memory>

#include "app/cli/common.h"
#include "io/jobs/study.h"

namespace metrack::app {

void add_study(CLI::App& app, Commands& run) {
  const auto study_opt = std::make_shared<io::StudyOptions>();
  auto* study = app.add_subcommand("study", "Reproduce a study of the paper on the simulated rig");
  auto* table1 = study->add_subcommand(
      "table1", "The paper's Table 1: calibration trained on A, B, A and B; validated on A and B");
  study->require_subcommand(1);
  table1
      ->add_option("--seed", study_opt->seed,
                   "Seed of the rig and of every recording (an integer 0 to 2^63-1)")
      ->check(seed_value())
      ->capture_default_str();
  table1->add_option("--method", study_opt->method, "paper-gd or lm")->capture_default_str();
  table1->add_option("--estimator", study_opt->estimator, "paper or precise")
      ->capture_default_str();
  table1
      ->add_option("--duration-scale", study_opt->duration_scale,
                   "Scale the recordings' durations (1 = the paper's)")
      ->capture_default_str();
  table1->add_option("--threads", study_opt->threads, "Recordings simulated in parallel")
      ->check(thread_count())
      ->capture_default_str();

  run.add(table1, [study_opt]() -> Outcome {
    const auto r = io::run_study_table1(*study_opt, cli_job("study"));
    if (r.cancelled) return interrupted("");
    std::fputs(io::format_table1(r).c_str(), stdout);
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
