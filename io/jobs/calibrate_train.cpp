// Training and evaluating a calibration (io/jobs/calibrate.h): pooled phases, the
// pairs' descents in parallel, distances under a calibration, before/after
// statistics.
#include "io/jobs/calibrate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "core/calibration/levenberg_marquardt.h"
#include "core/calibration/paper_gd.h"
#include "core/distance.h"
#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "core/estimator/spectral_wiener.h"
#include "core/pair_distance.h"
#include "core/rig_identity.h"
#include "io/rig_json.h"

namespace metrack::io {

std::map<std::string, Eigen::Matrix3d> pooled_phases(
    const std::vector<const RecordingFields*>& recs) {
  std::map<std::string, PhaseEstimator> pooled;
  std::map<std::string, Eigen::Matrix3d> prior;
  for (const auto* r : recs)
    for (const auto& p : r->pairs) {
      pooled[p.name].merge(p.phases);
      prior.emplace(p.name, p.prior);
    }
  std::map<std::string, Eigen::Matrix3d> out;
  for (const auto& [name, est] : pooled) out[name] = est.estimate(prior[name]);
  return out;
}

namespace {
calibration::FitResult fit(const calibration::CalibrationProblem& problem, const TrainOptions& o,
                           const std::string& pair) {
  const auto keep_on = [&](int iteration, double cost_m2) {
    if (o.on_iteration) o.on_iteration(pair, iteration, cost_m2);
    return !o.stop.stop_requested();
  };
  const std::string& method = o.method;
  if (method == "lm") return calibration::levenberg_marquardt(problem, {}, keep_on);
  return calibration::paper_gradient_descent(problem, {}, keep_on);
}
}  // namespace

CalibrationFile train_calibration(const std::vector<const RecordingFields*>& training,
                                  const TrainOptions& o, std::vector<std::string>* warnings,
                                  TrainingTrace* trace) {
  if (o.method != "paper-gd" && o.method != "lm")
    throw Error("--method " + o.method + ": expected paper-gd or lm");
  if (training.empty()) throw Error("no training recording given (--train)");
  CalibrationFile file;
  file.method = o.method;
  file.max_distance_m = o.max_distance_m;
  file.estimator = training.front()->estimator;
  for (const auto* r : training) {
    if (r->estimator != file.estimator)
      throw Error(r->label + ": its ratios are of --estimator " + r->estimator + ", " +
                  training.front()->label + "'s of " + file.estimator +
                  "; a calibration is trained with one estimator");
    file.training.push_back(r->label);
  }
  const auto phases = o.phases.empty() ? pooled_phases(training) : o.phases;
  if (trace) trace->phases = phases;

  struct Job {
    std::string name;
    std::vector<calibration::TrainingSample> samples;
    std::vector<double> before;  // uncalibrated distances of the samples in range
    std::vector<double> truth;
  };
  std::vector<Job> jobs;
  std::vector<std::string> skipped;
  for (const auto& [name, phi] : phases) {
    Job job;
    job.name = name;
    for (const auto* r : training) {
      const PairSeries* p = r->find(name);
      if (!p || p->truth_m.size() != p->time_s.size()) continue;
      for (std::size_t n = 0; n < p->time_s.size(); ++n) {
        const double truth = p->truth_m[n];
        if (!p->valid[n] || !std::isfinite(truth) || truth > o.max_distance_m) continue;
        const SignedField f = signed_field(p->ratio[n], p->scale, phi);
        job.samples.push_back({f.theta, truth});
        job.before.push_back(distance_from_norm(field_norm_unsigned(p->ratio[n], p->scale)));
        job.truth.push_back(truth);
      }
    }
    if (job.samples.size() < static_cast<std::size_t>(calibration::kWeightCount)) {
      char range[32];
      std::snprintf(range, sizeof range, "%g", o.max_distance_m);
      skipped.push_back(name + ": " + std::to_string(job.samples.size()) +
                        " training samples within " + range + " m");
      if (warnings)
        warnings->push_back(skipped.back() + ", fewer than the 27 weights: left uncalibrated");
      continue;
    }
    jobs.push_back(std::move(job));
  }
  if (jobs.empty()) {
    std::string detail, labels;
    for (const auto& s : skipped) detail += (detail.empty() ? "" : "; ") + s;
    for (const auto* r : training) labels += (labels.empty() ? "" : ", ") + r->label;
    throw Error(labels + ": no pair has at least 27 valid training samples (one per weight) "
                "within the range: " + detail);
  }

  std::mutex mutex;
  std::size_t next = 0;
  int done = 0;
  std::string failure;
  auto worker = [&] {
    while (true) {
      std::size_t k;
      {
        std::lock_guard lock(mutex);
        if (next >= jobs.size() || !failure.empty()) return;
        k = next++;
      }
      Job& job = jobs[k];
      try {
        const calibration::CalibrationProblem problem(job.samples, o.max_distance_m);
        const calibration::FitResult result = fit(problem, o, job.name);
        PairCalibrationRecord rec;
        rec.calibration.weights = result.weights;
        rec.calibration.phase_rad = phases.at(job.name);
        rec.train_samples = job.samples.size();
        rec.iterations = result.iterations;
        rec.stop_reason = std::string(calibration::to_string(result.stop_reason));
        std::vector<double> after(job.samples.size());
        for (std::size_t n = 0; n < after.size(); ++n)
          after[n] = calibrated_distance(job.samples[n].theta, result.weights);
        rec.train_mae_before_m =
            calibration::pair_error_stats(job.before, job.truth, o.max_distance_m).mae_m;
        rec.train_mae_after_m =
            calibration::pair_error_stats(after, job.truth, o.max_distance_m).mae_m;
        std::lock_guard lock(mutex);
        file.pairs[job.name] = rec;
        if (trace) {
          auto& curve = trace->cost_curves_m2[job.name];
          curve.assign(1, result.cost_before_m2);
          curve.insert(curve.end(), result.costs_m2.begin(), result.costs_m2.end());
        }
        ++done;
        if (o.on_pair_done) o.on_pair_done(done, static_cast<int>(jobs.size()));
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex);
        failure = job.name + ": " + e.what();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, o.threads); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (!failure.empty()) throw Error(failure);
  return file;
}

std::vector<double> pair_distances(const PairSeries& p, const CalibrationFile* cal) {
  const PairCalibrationRecord* rec = nullptr;
  if (cal) {
    const auto it = cal->pairs.find(p.name);
    if (it != cal->pairs.end()) rec = &it->second;
  }
  std::vector<double> out(p.time_s.size(), std::nan(""));
  const PairRatios rotation = rec ? phase_rotation(rec->calibration.phase_rad) : PairRatios{};
  const PairWeights* weights = rec ? &rec->calibration.weights : nullptr;
  for (std::size_t n = 0; n < out.size(); ++n) {
    if (!p.valid[n]) continue;
    out[n] = pair_distance(p.ratio[n], p.scale, rotation, weights);
  }
  if (p.ratio_unsmoothed.size() == out.size() && p.window_s > 0.0 && p.time_s.size() >= 2) {
    std::vector<double> raw(out.size(), std::nan(""));
    for (std::size_t n = 0; n < out.size(); ++n)
      if (p.valid[n]) raw[n] = pair_distance(p.ratio_unsmoothed[n], p.scale, rotation, weights);
    // Consecutive full frames: their spacing is the frame period exactly.
    const double frame_rate_hz = 1.0 / (p.time_s[1] - p.time_s[0]);
    out = estimator::spectral_wiener(out, raw,
                                     estimator::offline_spectral(frame_rate_hz, p.window_s));
  }
  return out;
}

std::vector<PairEvaluation> evaluate_recordings(const std::vector<const RecordingFields*>& recs,
                                                const CalibrationFile* cal, double max_distance_m,
                                                const std::vector<std::string>& only_pairs) {
  std::vector<PairEvaluation> out;
  for (const auto* r : recs)
    if (cal && r->estimator != cal->estimator)
      throw Error(r->label + ": its ratios are of --estimator " + r->estimator +
                  ", the calibration was trained with --estimator " + cal->estimator);
  for (const auto* r : recs)
    for (const auto& p : r->pairs) {
      if (!only_pairs.empty() &&
          std::find(only_pairs.begin(), only_pairs.end(), p.name) == only_pairs.end())
        continue;
      PairEvaluation e;
      e.recording = r->label;
      e.pair = p.name;
      e.before =
          calibration::pair_error_stats(pair_distances(p, nullptr), p.truth_m, max_distance_m);
      e.after = calibration::pair_error_stats(pair_distances(p, cal), p.truth_m, max_distance_m);
      if (e.before.count == 0) continue;  // the pair never came within range here
      out.push_back(e);
    }
  return out;
}

MaeSummary summarize(const std::vector<PairEvaluation>& evals, bool after) {
  MaeSummary s;
  double sum = 0.0;
  for (const auto& e : evals) {
    const auto& st = after ? e.after : e.before;
    if (st.count == 0 || !std::isfinite(st.mae_m)) continue;
    sum += st.mae_m;
    ++s.pairs;
    if (st.mae_m > s.max_m) {
      s.max_m = st.mae_m;
      s.worst = e.pair + " (" + e.recording + ")";
    }
  }
  s.mean_m = s.pairs ? sum / static_cast<double>(s.pairs) : std::nan("");
  return s;
}

CalibrateReport calibrate_recordings(const std::vector<const RecordingFields*>& tr,
                                     const std::vector<const RecordingFields*>& va,
                                     const TrainOptions& options, const std::string& fingerprint,
                                     const JobContext& job) {
  CalibrateReport report;
  for (const auto* list : {&tr, &va})
    for (const RecordingFields* r : *list) {
      if (r->reference_from_lsl) {
        report.alignments.push_back({r->label, 0.0, r->lsl_check, true, r->lsl_check_error});
        if (r->lsl_check && std::abs(r->lsl_check->offset_s) > kLslAlignmentWarnS)
          report.warnings.push_back(r->label + ": the LSL time stamps and cross-correlation disagree by " +
                                    std::to_string(r->lsl_check->offset_s * 1e3) +
                                    " ms: check the motion-capture clock and --lsl-map");
        continue;
      }
      if (r->reference_stored || (!r->alignment && r->reference_offset_s == 0.0)) continue;
      report.alignments.push_back({r->label, r->reference_offset_s, r->alignment, false, {}});
      // Periodic motion (gait) has near-equal peaks one stride apart.
      if (r->alignment && r->alignment->correlation - r->alignment->next_best_correlation < 0.002)
        report.warnings.push_back(r->label +
                                  ": the reference's time offset is ambiguous (correlation " +
                                  std::to_string(r->alignment->correlation) + ", another offset " +
                                  std::to_string(r->alignment->next_best_correlation) +
                                  "); check it, or give --align SECONDS");
    }
  TrainOptions topt = options;
  if (!topt.stop.stop_possible()) topt.stop = job.stop_token();
  const auto user_done = options.on_pair_done;
  topt.on_pair_done = [&](int done, int all) {
    job.progress(static_cast<double>(done) / all);
    if (user_done) user_done(done, all);
  };
  report.calibration = train_calibration(tr, topt, &report.warnings, &report.trace);
  report.calibration.rig_fingerprint = fingerprint;
  // The hardware fields of that rig, so that applying the calibration to
  // another rig can say what differs (core/rig_identity.h).
  for (const RecordingFields* r : tr) {
    if (fingerprint.empty() || r->rig_json.empty()) continue;
    const Rig rig = parse_rig(r->rig_json, r->label + ": its rig");
    if (rig_fingerprint(rig) != fingerprint) continue;
    report.calibration.rig_hardware = rig_hardware_fields(rig);
    break;
  }
  report.cancelled = topt.stop.stop_requested();
  report.training = evaluate_recordings(tr, &report.calibration, topt.max_distance_m);
  report.validation = evaluate_recordings(va, &report.calibration, topt.max_distance_m);
  return report;
}

}  // namespace metrack::io
