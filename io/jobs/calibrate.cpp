// run_calibrate (io/jobs/calibrate.h): the CLI's calibration run from its options:
// inputs checked, recordings loaded or a set read, trained, evaluated, written.
// Its steps live beside it: calibrate_load.cpp, calibrate_train.cpp,
// calibrate_set.cpp, calibrate_report.cpp.
#include "io/jobs/calibrate.h"

#include <algorithm>
#include <optional>

#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "core/rig_identity.h"
#include "io/distances_tsv.h"
#include "io/output_file.h"
#include "io/rig_json.h"

namespace metrack::io {

CalibrateReport run_calibrate(const CalibrateOptions& o, const JobContext& job) {
  const bool from_set = !o.set_path.empty();
  if (from_set && (!o.train.empty() || !o.validate.empty()))
    throw Error(
        "calibrate: --set retrains a calibration set on its own recordings; give "
        "either --set or --train/--validate");
  if (!from_set && o.train.empty())
    throw Error("calibrate: give at least one --train AUDIO:REFERENCE (or SESSION.h5, or --set)");
  if (!(o.train_options.max_distance_m > 0.0)) throw Error("--max-distance must be positive");
  // Every file of the run is an input the calibration must not replace.
  std::vector<std::string> inputs;
  if (!o.rig_path.empty()) inputs.push_back(o.rig_path);
  if (from_set) inputs.push_back(o.set_path);
  for (const auto* list : {&o.train, &o.validate})
    for (const auto& spec : *list) {
      const auto files = spec_files(spec, o.rig_path);
      inputs.insert(inputs.end(), files.begin(), files.end());
    }
  std::optional<OutputFile> out;
  if (!o.out_path.empty()) out.emplace(o.out_path, inputs, o.force, FileKind::kJson, "--out");
  std::optional<OutputFile> set_out;
  if (!o.set_out_path.empty()) {
    if (!o.out_path.empty() && same_path(o.set_out_path, o.out_path))
      throw Error("--set-out and --out name the same file");
    set_out.emplace(o.set_out_path, inputs, o.force, FileKind::kSession, "--set-out");
  }
  std::vector<RecordingFields> train, validate;
  std::string fingerprint, rig_json;
  TrainOptions topt = o.train_options;
  // Progress: loading takes a recording's share each, training one more.
  const double recordings = static_cast<double>(o.train.size() + o.validate.size());
  const double loading_share = from_set ? 0.0 : recordings / (recordings + 1.0);
  if (from_set) {
    const CalibrationSet set = read_calibration_set(o.set_path);
    std::vector<bool> is_validation;
    auto recs = recordings_of_set(set, &is_validation);
    for (std::size_t i = 0; i < recs.size(); ++i)
      (is_validation[i] ? validate : train).push_back(std::move(recs[i]));
    if (train.empty()) throw Error(o.set_path + ": holds no training recording");
    fingerprint = set.rig_fingerprint;
    rig_json = set.rig_json;
    // A set of metrack before 0.5 holds the fingerprint's earlier version: the
    // calibration gets today's, of the same rig.
    if (!rig_json.empty()) {
      const Rig set_rig = parse_rig(rig_json, o.set_path + ": its rig");
      if (rig_fingerprint_matches(fingerprint, set_rig)) fingerprint = rig_fingerprint(set_rig);
    }
    topt.phases = set.phases_rad;
    if (!o.rig_path.empty()) {
      const Rig rig = read_rig_file(o.rig_path);
      if (!rig_fingerprint_matches(set.rig_fingerprint, rig))
        throw Error(o.set_path + ": was recorded with another rig than " + o.rig_path +
                    " (fingerprints " + set.rig_fingerprint + " and " + rig_fingerprint(rig) + ")");
    }
  } else {
    std::vector<std::string> specs = o.train;
    specs.insert(specs.end(), o.validate.begin(), o.validate.end());
    // The recordings are read whole (a stop request is honoured by the
    // descents, which then keep their best weights so far), as many at once
    // as training threads; the first failure (in the order given) is reported.
    // Only a precise training needs the slope fit's ratios.
    const bool slope_fit = !o.estimator.empty() && estimator::parse_estimator(o.estimator) ==
                                                       estimator::Estimator::kPrecise;
    auto loaded = load_recordings(specs, o.rig_path, o.align, o.train_options.threads,
                                  job.unstoppable().part(0.0, loading_share), slope_fit);
    for (std::size_t k = 0; k < loaded.size(); ++k) {
      if (!loaded[k].fields) throw Error(loaded[k].error);
      (k < o.train.size() ? train : validate).push_back(std::move(*loaded[k].fields));
    }
    // Pairs of the main rig (the calibration must match it).
    if (!o.rig_path.empty()) {
      const Rig rig = read_rig_file(o.rig_path);
      fingerprint = rig_fingerprint(rig);
      rig_json = rig_text(rig);
      const auto names = pair_names(rig);
      for (const auto& r : train)
        for (const auto& p : r.pairs)
          if (std::find(names.begin(), names.end(), p.name) == names.end())
            throw Error(r.label + ": pair " + p.name + " is not a pair of " + o.rig_path);
    }
  }
  if (!o.estimator.empty())
    for (auto* list : {&train, &validate})
      for (RecordingFields& r : *list) apply_estimator(r, o.estimator);
  std::vector<const RecordingFields*> tr, va;
  for (const auto& r : train) tr.push_back(&r);
  for (const auto& r : validate) va.push_back(&r);
  CalibrateReport report =
      calibrate_recordings(tr, va, topt, fingerprint, job.part(loading_share, 1.0));
  // Both files complete under their temporary names before either is renamed.
  if (set_out)
    write_calibration_set(set_out->temp_path(),
                          make_calibration_set(report, tr, va, topt, rig_json, o.operator_name));
  if (out) {
    write_text(*out, calibration_text(report.calibration));
    out->commit();
  }
  if (set_out) set_out->commit();
  return report;
}

}  // namespace metrack::io
