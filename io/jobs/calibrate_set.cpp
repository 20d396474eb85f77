// A calibration's recordings and results as a calibration set and back
// (io/jobs/calibrate.h, docs/user/formats/calibration-set-format.md).
#include "io/jobs/calibrate.h"

#include <filesystem>
#include <limits>

#include "io/file_digest.h"
#include "io/output_file.h"

namespace metrack::io {

CalibrationSet make_calibration_set(const CalibrateReport& report,
                                    const std::vector<const RecordingFields*>& train,
                                    const std::vector<const RecordingFields*>& validate,
                                    const TrainOptions& options, const std::string& rig_json,
                                    const std::string& operator_name) {
  CalibrationSet set;
  set.calibration_json = calibration_text(report.calibration);
  set.rig_json = rig_json;
  set.rig_fingerprint = report.calibration.rig_fingerprint;
  set.method = report.calibration.method;
  set.max_distance_m = report.calibration.max_distance_m;
  set.threads = options.threads;
  set.operator_name = operator_name;
  set.phases_rad = report.trace.phases;
  set.cost_curves_m2 = report.trace.cost_curves_m2;
  const auto file_name = [](const std::string& path) {
    return std::filesystem::path(path).filename().string();
  };
  for (const auto& [role, list] :
       {std::pair{"training", &train}, std::pair{"validation", &validate}})
    for (const RecordingFields* r : *list) {
      CalibrationSetRecording rec;
      rec.role = role;
      rec.label = r->label;
      if (!r->audio_path.empty()) {
        rec.file_name = file_name(r->audio_path);
        rec.sha256 = sha256_of_file(r->audio_path);
      }
      if (!r->reference_path.empty()) {
        rec.reference_file = file_name(r->reference_path);
        rec.reference_sha256 = sha256_of_file(r->reference_path);
      }
      rec.duration_s = r->duration_s;
      rec.subject = r->subject;
      rec.task = r->task;
      rec.reference_offset_s = r->reference_offset_s;
      rec.alignment = alignment_name(*r);
      if (r->alignment) {
        rec.correlation = r->alignment->correlation;
        rec.next_best_correlation = r->alignment->next_best_correlation;
      }
      for (const PairSeries& p : r->pairs) {
        CalibrationSetPair out;
        out.name = p.name;
        out.scale = p.scale;
        out.prior = p.prior;
        out.time_s = p.time_s;
        out.ratio = p.ratio;
        out.valid = p.valid;
        out.reference_m = p.truth_m;
        if (out.reference_m.size() != out.time_s.size())
          out.reference_m.assign(out.time_s.size(), std::numeric_limits<double>::quiet_NaN());
        rec.pairs.push_back(std::move(out));
      }
      set.recordings.push_back(std::move(rec));
    }
  for (const auto& [role, list] :
       {std::pair{"training", &report.training}, std::pair{"validation", &report.validation}})
    for (const PairEvaluation& e : *list) {
      CalibrationSetResult row;
      row.role = role;
      row.recording = e.recording;
      row.pair = e.pair;
      row.count = static_cast<std::int64_t>(e.before.count);
      row.mae_before_m = e.before.mae_m;
      row.mae_after_m = e.after.mae_m;
      row.rmse_before_m = e.before.rmse_m;
      row.rmse_after_m = e.after.rmse_m;
      row.bias_before_m = e.before.mean_error_m;
      row.bias_after_m = e.after.mean_error_m;
      set.results.push_back(row);
    }
  return set;
}

void write_calibration_set_file(const std::string& path, const CalibrationSet& set,
                                const std::vector<std::string>& inputs, bool force) {
  OutputFile out(path, inputs, force, FileKind::kSession, "the calibration set");
  write_calibration_set(out.temp_path(), set);
  out.commit();
}

std::vector<RecordingFields> recordings_of_set(const CalibrationSet& set,
                                               std::vector<bool>* is_validation) {
  std::vector<RecordingFields> out;
  if (is_validation) is_validation->clear();
  // The stored ratios are those the calibration was trained with.
  const std::string estimator =
      parse_calibration(set.calibration_json, "the set's /calibration_json").estimator;
  for (const auto& rec : set.recordings) {
    RecordingFields r;
    r.estimator = estimator;
    r.label = rec.label;
    r.reference_offset_s = rec.reference_offset_s;
    r.reference_stored = rec.alignment == "stored";
    r.duration_s = rec.duration_s;
    r.subject = rec.subject;
    r.task = rec.task;
    r.rig_json = set.rig_json;
    r.rig_fingerprint = set.rig_fingerprint;
    for (const auto& p : rec.pairs) {
      PairSeries s;
      s.name = p.name;
      s.scale = p.scale;
      s.prior = p.prior;
      s.time_s = p.time_s;
      s.ratio = p.ratio;
      s.valid = p.valid;
      s.truth_m = p.reference_m;
      r.pairs.push_back(std::move(s));
    }
    if (is_validation) is_validation->push_back(rec.role == "validation");
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace metrack::io
