// metrack evaluate: distances against the optical reference.
#include <cstdio>
#include <memory>

#include "app/cli/common.h"
#include "core/plausible_range.h"
#include "io/jobs/evaluate.h"

namespace metrack::app {

void add_evaluate(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  const auto eval = std::make_shared<io::EvaluateOptions>();
  auto* evaluate = app.add_subcommand(
      "evaluate", "Distances against the optical reference: per-pair MAE, mean and max");
  evaluate->add_option("--rig", eval->rig_path, "rig.json")->required();
  evaluate->add_option("--distances", eval->distances_path, "Distances TSV")->required();
  evaluate->add_option("--reference", eval->reference_path, "Reference TSV")->required();
  evaluate->add_option("--max-distance", eval->max_distance_m, "Range in metres")
      ->check(plausible(range::kDistanceM))
      ->capture_default_str();

  run.add(evaluate, [eval]() -> Outcome {
    const auto r = io::run_evaluate(*eval);
    for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    std::fputs(io::format_evaluation(r).c_str(), stdout);
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
