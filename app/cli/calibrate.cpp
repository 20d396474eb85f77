// metrack calibrate: the spatial calibration trained against the optical
// reference.
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli/common.h"
#include "core/plausible_range.h"
#include "io/jobs/calibrate.h"

namespace metrack::app {

void add_calibrate(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  struct State {
    io::CalibrateOptions cal;
    std::string align = "none";
  };
  const auto s = std::make_shared<State>();
  auto& cal = s->cal;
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
  calibrate
      ->add_option("--align", s->align,
                   "Align each reference in time with its audio: none (default), auto, or an "
                   "offset in seconds (a reference sample stamped t is at audio time t + offset)")
      ->capture_default_str();
  calibrate->add_option("--out", cal.out_path, "Calibration JSON to write")->required();
  calibrate->add_option("--set-out", cal.set_out_path,
                        "Calibration set (HDF5, metrack-calibration-set/1) to write: the "
                        "calibration, each recording's id and per-frame training data, the tables");
  calibrate->add_option("--operator", cal.operator_name, "Operator, stored in --set-out");
  calibrate->add_flag("--force", cal.force, "Replace an existing --out or --set-out");

  run.add(calibrate, [s]() -> Outcome {
    auto& cal = s->cal;
    // Ctrl-C stops the descents (the recordings are read whole); each pair
    // keeps its best weights so far and the file is still written, then the
    // status is "interrupted".
    cal.align = io::parse_alignment(s->align);
    const auto r = io::run_calibrate(cal, cli_job("calibrate"));
    std::fputs(io::format_calibrate_report(r).c_str(), stdout);
    std::printf("wrote %s\n", cal.out_path.c_str());
    if (!cal.set_out_path.empty())
      std::printf("wrote %s: the calibration set (what it was trained on)\n",
                  cal.set_out_path.c_str());
    return r.cancelled ? Outcome::kInterrupted : Outcome::kOk;
  });
}

}  // namespace metrack::app
