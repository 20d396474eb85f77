#include "io/jobs/calibrate.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "core/calibration/levenberg_marquardt.h"
#include "core/calibration/paper_gd.h"
#include "core/distance.h"
#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "core/estimator/spectral_wiener.h"
#include "core/pair_distance.h"
#include "core/pipeline.h"
#include "core/stream_processor.h"
#include "io/audio_file.h"
#include "io/distances_tsv.h"
#include "io/file_digest.h"
#include "io/output_file.h"
#include "io/record/raw_sample_reader.h"
#include "io/reference_tsv.h"
#include "io/rig_json.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

const PairSeries* RecordingFields::find(const std::string& pair) const {
  for (const auto& p : pairs)
    if (p.name == pair) return &p;
  return nullptr;
}

RecordingFields collect_fields(const Rig& rig, int channels, const SampleSource& source,
                               const std::string& label, double expected_frames,
                               const JobContext& job, const std::vector<std::string>& keep_pairs,
                               bool slope_fit) {
  RecordingFields rec;
  rec.label = label;
  PipelineOptions options;
  options.input_channel_count = channels;
  options.phase_learning_frames = 0;     // accumulate phase statistics over the whole recording
  options.amplitude_slopes = slope_fit;  // both estimators' ratios (apply_estimator)
  FramePipeline pipeline(rig, options);
  std::vector<int> index;  // pipeline pair of each kept series
  for (int a = 0, k = 0; a < static_cast<int>(rig.actuators.size()); ++a)
    for (int s = 0; s < static_cast<int>(rig.sensors.size()); ++s, ++k) {
      PairSeries p;
      p.name = rig.pair_name(a, s);
      if (!keep_pairs.empty() &&
          std::find(keep_pairs.begin(), keep_pairs.end(), p.name) == keep_pairs.end())
        continue;
      p.scale = pair_scale(rig, a, s);
      p.prior = pair_phase_prior(rig, a, s);
      p.window_s = rig.matched_filter_length / rig.sample_rate_hz;
      rec.pairs.push_back(std::move(p));
      index.push_back(k);
    }
  StreamProcessor stream(pipeline, [&](const FrameResult& r) {
    if (!r.window_full) return;
    for (std::size_t k = 0; k < rec.pairs.size(); ++k) {
      PairSeries& p = rec.pairs[k];
      const PairResult& pr = r.pairs[index[k]];
      p.time_s.push_back(r.time_s);
      p.ratio.push_back(pr.ratio);
      if (slope_fit) p.ratio_fit.push_back(pr.ratio_fit);
      p.valid.push_back(pr.valid ? 1 : 0);
    }
  });
  std::vector<float> buffer(static_cast<std::size_t>(12000) * channels);
  double done = 0;
  while (const SampleIndex n = source(buffer.data(), 12000)) {
    stream.push(std::span<const float>(buffer.data(), static_cast<std::size_t>(n) * channels));
    done += static_cast<double>(n);
    if (expected_frames > 0) job.progress(done / expected_frames);
  }
  const auto& est = pipeline.phase_estimators();
  for (std::size_t k = 0; k < rec.pairs.size(); ++k) rec.pairs[k].phases = est[index[k]];
  return rec;
}

void apply_estimator(RecordingFields& rec, const std::string& name) {
  const estimator::Estimator wanted = estimator::parse_estimator(name);
  if (rec.estimator == name) return;
  if (wanted == estimator::Estimator::kPaper)
    throw Error(rec.label + ": its field ratios were smoothed for --estimator " + rec.estimator +
                "; the paper's estimator needs the raw ratios (load the recording again)");
  for (const PairSeries& p : rec.pairs)
    if (p.ratio_fit.size() != p.ratio.size())
      throw Error(rec.label +
                  ": holds the paper estimator's ratios only (a calibration set "
                  "trained with it); --estimator precise needs the recordings");
  for (PairSeries& p : rec.pairs) {
    // Consecutive full frames: the spacing of their time stamps is the frame
    // period exactly (F / fs).
    const double frame_rate_hz =
        p.time_s.size() >= 2 ? 1.0 / (p.time_s[1] - p.time_s[0]) : 48000.0 / 512.0;
    p.ratio =
        estimator::smooth_series(p.ratio_fit, p.valid, estimator::offline_smoothing(frame_rate_hz));
    p.ratio_unsmoothed = std::move(p.ratio_fit);
    p.ratio_fit = {};
  }
  rec.estimator = name;
}

ReferenceAlignment parse_alignment(const std::string& text) {
  if (text == "none" || text.empty()) return {};
  if (text == "auto") return {ReferenceAlignment::Mode::kAuto, 0.0};
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v) || std::abs(v) > 3600.0)
    throw Error("--align " + text + ": expected auto, none or an offset in seconds (e.g. 0.137)");
  return {ReferenceAlignment::Mode::kFixed, v};
}

RecordingFields read_recording(const std::string& rig_path, const std::string& audio_path,
                               const std::string& reference_path, const JobContext& job,
                               const ReferenceAlignment& align, bool slope_fit) {
  // The audio: an audio file with the given rig, or an acquisition session's
  // raw samples with its own rig (recorded on hardware, whose optical
  // reference comes as a file).
  RawSampleReader source(is_session_spec(audio_path) ? std::string() : audio_path,
                         is_session_spec(audio_path) ? audio_path : std::string(), "calibrate");
  const Rig rig = source.is_session() ? source.session_rig() : read_rig_file(rig_path);
  if (!source.is_session()) check_audio_matches_rig(source.info(), audio_path, rig, rig_path);
  const ReferenceTrack track = read_reference_tsv(reference_path);
  std::vector<std::string> nodes;
  for (const auto& a : rig.actuators) nodes.push_back(a.name);
  for (const auto& s : rig.sensors) nodes.push_back(s.name);
  require_reference_nodes(track, nodes, reference_path);
  const double audio_end_s =
      static_cast<double>(source.info().frames) / source.info().sample_rate_hz;
  if (track.time_s.back() < 0.0 || track.time_s.front() > audio_end_s)
    throw Error(reference_path + ": covers " + std::to_string(track.time_s.front()) + " to " +
                std::to_string(track.time_s.back()) + " s, which does not overlap " + audio_path +
                " (0 to " + std::to_string(audio_end_s) + " s)");
  RecordingFields rec = collect_fields(
      rig, source.info().channels, [&](float* b, SampleIndex n) { return source.read(b, n); },
      audio_path, static_cast<double>(source.info().frames), job, {}, slope_fit);
  rec.audio_path = audio_path;
  rec.reference_path = reference_path;
  rec.rig_json = rig_text(rig);
  rec.rig_fingerprint = rig_fingerprint(rig);
  rec.duration_s = audio_end_s;
  if (source.is_session()) {
    const SessionMetadata meta = SessionReader(audio_path).metadata();
    rec.subject = meta.subject;
    rec.task = meta.task;
  }
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t s = 0; s < rig.sensors.size(); ++s)
      rec.reference_nodes.push_back(
          {track.node_index(rig.actuators[a].name), track.node_index(rig.sensors[s].name)});
  rec.reference = std::make_shared<const ReferenceTrack>(track);
  if (align.mode == ReferenceAlignment::Mode::kAuto) {
    try {
      align_recording(rec);
    } catch (const Error& e) {
      throw Error(reference_path + ": cannot be aligned with " + audio_path + ": " + e.what());
    }
  } else {
    set_reference_offset(rec,
                         align.mode == ReferenceAlignment::Mode::kFixed ? align.offset_s : 0.0);
  }
  return rec;
}

void align_recording(RecordingFields& rec) {
  if (!rec.reference || rec.reference_nodes.size() != rec.pairs.size())
    throw Error(rec.label + ": its reference is stored per frame (nothing to align)");
  // The uncalibrated ME distances on the audio clock against the reference
  // distances on the reference's own clock, pair by pair.
  std::vector<calibration::TimeSeries> me, reference;
  for (std::size_t k = 0; k < rec.pairs.size(); ++k) {
    const PairSeries& p = rec.pairs[k];
    me.push_back({p.time_s, pair_distances(p, nullptr)});
    const auto [na, nb] = rec.reference_nodes[k];
    reference.push_back({rec.reference->time_s,
                         reference_distances(*rec.reference, na, nb, rec.reference->time_s)});
  }
  const calibration::AlignmentResult found = calibration::align_reference(me, reference);
  set_reference_offset(rec, found.offset_s);
  rec.alignment = found;
}

std::string alignment_name(const RecordingFields& rec) {
  if (rec.reference_stored) return "stored";
  if (rec.alignment) return "auto";
  return rec.reference_offset_s != 0.0 ? "given" : "none";
}

void set_reference_offset(RecordingFields& rec, double offset_s) {
  if (!rec.reference || rec.reference_nodes.size() != rec.pairs.size())
    throw Error(rec.label + ": its reference is stored per frame (no time offset to change)");
  if (!std::isfinite(offset_s)) throw Error(rec.label + ": the reference offset is not finite");
  rec.reference_offset_s = offset_s;
  for (std::size_t k = 0; k < rec.pairs.size(); ++k) {
    PairSeries& p = rec.pairs[k];
    // A reference sample stamped t happened at audio time t + offset.
    std::vector<double> at = p.time_s;
    for (double& t : at) t -= offset_s;
    const auto [na, nb] = rec.reference_nodes[k];
    p.truth_m = reference_distances(*rec.reference, na, nb, at);
  }
}

std::string most_moving_pair(const RecordingFields& rec) {
  std::string best;
  double best_std = -1.0;
  for (const auto& p : rec.pairs) {
    double sum = 0.0, sum2 = 0.0;
    std::size_t n = 0;
    for (const double d : p.truth_m)
      if (std::isfinite(d)) {
        sum += d;
        sum2 += d * d;
        ++n;
      }
    if (n < 2) continue;
    const double mean = sum / static_cast<double>(n);
    const double sd = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean));
    if (sd > best_std) {
      best_std = sd;
      best = p.name;
    }
  }
  return best;
}

RecordingFields read_session_recording(const std::string& session_path, const JobContext& job,
                                       bool slope_fit) {
  RawSampleReader source({}, session_path, "calibrate");
  if (!source.is_session())
    throw Error(session_path +
                ": not an acquisition session (calibrate trains on metrack-session "
                "files or AUDIO:REFERENCE pairs)");
  const Rig rig = source.session_rig();
  // Its stored per-frame reference (not the field matrices or coil currents:
  // the frames are re-processed from the raw samples below).
  const SessionReader reader(session_path);
  const SessionWindow stored = reader.read_frames(0, reader.frame_count());
  bool any = false;
  for (const auto& series : stored.reference_distance_m)
    for (const double d : series) any = any || std::isfinite(d);
  if (!any)
    throw Error(session_path +
                ": stores no reference distances (a recording on hardware has none: calibrate "
                "from its raw samples and the optical reference, exported with `metrack "
                "export-audio`, as AUDIO:REFERENCE)");
  RecordingFields rec = collect_fields(
      rig, source.info().channels, [&](float* b, SampleIndex n) { return source.read(b, n); },
      session_path, static_cast<double>(source.info().frames), job, {}, slope_fit);
  if (stored.reference_distance_m.size() != rec.pairs.size())
    throw Error(session_path + ": its reference has " +
                std::to_string(stored.reference_distance_m.size()) + " pairs, its rig " +
                std::to_string(rec.pairs.size()));
  rec.reference_stored = true;
  rec.audio_path = session_path;
  rec.rig_json = rig_text(rig);
  rec.rig_fingerprint = rig_fingerprint(rig);
  rec.duration_s = static_cast<double>(source.info().frames) / source.info().sample_rate_hz;
  rec.subject = reader.metadata().subject;
  rec.task = reader.metadata().task;
  // The session's rows and the frames re-processed here come from the same
  // time-base formula (core/frame_time.h): matched by time.
  for (std::size_t k = 0; k < rec.pairs.size(); ++k) {
    PairSeries& p = rec.pairs[k];
    p.truth_m.assign(p.time_s.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t n = 0; n < p.time_s.size(); ++n) {
      const auto it =
          std::lower_bound(stored.time_s.begin(), stored.time_s.end(), p.time_s[n] - 1e-6);
      if (it != stored.time_s.end() && std::abs(*it - p.time_s[n]) < 1e-6)
        p.truth_m[n] =
            stored.reference_distance_m[k][static_cast<std::size_t>(it - stored.time_s.begin())];
    }
  }
  return rec;
}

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

namespace {
struct Spec {
  std::string rig, audio, reference;
};
Spec parse_spec(const std::string& spec, const std::string& default_rig) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto colon = spec.find(':', start);
    parts.push_back(
        spec.substr(start, colon == std::string::npos ? std::string::npos : colon - start));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  // An empty part (":", "a.wav:") would reach the readers as a missing
  // --audio or file name, which calibrate has no option for: name the part.
  const char* names[3] = {"RIG", "AUDIO", "REFERENCE"};
  for (std::size_t i = 0; parts.size() >= 2 && parts.size() <= 3 && i < parts.size(); ++i)
    if (parts[i].empty())
      throw Error("recording \"" + spec + "\": its " + names[i + 3 - parts.size()] +
                  " part is empty (expected SESSION.h5, AUDIO:REFERENCE or RIG:AUDIO:REFERENCE)");
  if (parts.size() == 2) return {default_rig, parts[0], parts[1]};
  if (parts.size() == 3) return {parts[0], parts[1], parts[2]};
  throw Error("recording \"" + spec +
              "\": expected SESSION.h5, AUDIO:REFERENCE or RIG:AUDIO:REFERENCE");
}
}  // namespace

// A session (its own rig, raw samples and stored reference): one path, .h5.
bool is_session_spec(const std::string& spec) {
  return spec.find(':') == std::string::npos && spec.size() > 3 &&
         spec.compare(spec.size() - 3, 3, ".h5") == 0;
}

std::vector<std::string> spec_files(const std::string& spec, const std::string& rig_path) {
  if (is_session_spec(spec)) return {spec};
  const Spec s = parse_spec(spec, rig_path);
  return {s.rig, s.audio, s.reference};
}

RecordingFields load_recording(const std::string& spec, const std::string& rig_path,
                               const ReferenceAlignment& align, const JobContext& job,
                               bool slope_fit) {
  if (is_session_spec(spec)) return read_session_recording(spec, job, slope_fit);
  const Spec s = parse_spec(spec, rig_path);
  if (s.rig.empty()) throw Error("calibrate: --rig is needed for " + spec);
  return read_recording(s.rig, s.audio, s.reference, job, align, slope_fit);
}

std::vector<LoadedRecording> load_recordings(const std::vector<std::string>& specs,
                                             const std::string& rig_path,
                                             const ReferenceAlignment& align, int threads,
                                             const JobContext& job, bool slope_fit) {
  std::vector<LoadedRecording> out(specs.size());
  std::vector<std::atomic<double>> done(specs.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  const auto report = [&] {
    double sum = 0.0;
    for (const auto& d : done) sum += d.load();
    const std::lock_guard lock(progress_mutex);  // the sink is not thread-safe
    job.progress(sum / static_cast<double>(std::max<std::size_t>(1, specs.size())));
  };
  const auto worker = [&] {
    for (std::size_t k = next++; k < specs.size(); k = next++) {
      const JobContext part(job.stop_token(), [&, k](double f) {
        done[k] = f;
        report();
      });
      try {
        out[k].fields = load_recording(specs[k], rig_path, align, part, slope_fit);
      } catch (const std::exception& e) {
        out[k].error = e.what();
      }
      done[k] = 1.0;
    }
  };
  std::vector<std::thread> pool;
  const int n = std::clamp(threads, 1, static_cast<int>(std::max<std::size_t>(1, specs.size())));
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  report();
  return out;
}

CalibrateReport calibrate_recordings(const std::vector<const RecordingFields*>& tr,
                                     const std::vector<const RecordingFields*>& va,
                                     const TrainOptions& options, const std::string& fingerprint,
                                     const JobContext& job) {
  CalibrateReport report;
  for (const auto* list : {&tr, &va})
    for (const RecordingFields* r : *list) {
      if (r->reference_stored || (!r->alignment && r->reference_offset_s == 0.0)) continue;
      report.alignments.push_back({r->label, r->reference_offset_s, r->alignment});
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
  report.cancelled = topt.stop.stop_requested();
  report.training = evaluate_recordings(tr, &report.calibration, topt.max_distance_m);
  report.validation = evaluate_recordings(va, &report.calibration, topt.max_distance_m);
  return report;
}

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
    topt.phases = set.phases_rad;
    if (!o.rig_path.empty()) {
      const Rig rig = read_rig_file(o.rig_path);
      if (rig_fingerprint(rig) != set.rig_fingerprint)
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

std::string format_calibrate_report(const CalibrateReport& r) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "calibration (%s, range %.2f m): %zu pairs\n",
                r.calibration.method.c_str(), r.calibration.max_distance_m,
                r.calibration.pairs.size());
  out += line;
  std::snprintf(line, sizeof line, "%-8s %9s %6s %-18s %12s %12s\n", "pair", "samples", "iter",
                "stop", "before_cm", "after_cm");
  out += line;
  for (const auto& [name, p] : r.calibration.pairs) {
    std::snprintf(line, sizeof line, "%-8s %9zu %6d %-18s %12.3f %12.3f\n", name.c_str(),
                  p.train_samples, p.iterations, p.stop_reason.c_str(), 100 * p.train_mae_before_m,
                  100 * p.train_mae_after_m);
    out += line;
  }
  for (const auto& a : r.alignments) {
    if (a.alignment)
      std::snprintf(line, sizeof line,
                    "reference offset %+.4f s (auto: correlation %.4f, next best %.4f): %s\n",
                    a.offset_s, a.alignment->correlation, a.alignment->next_best_correlation,
                    a.recording.c_str());
    else
      std::snprintf(line, sizeof line, "reference offset %+.4f s (given): %s\n", a.offset_s,
                    a.recording.c_str());
    out += line;
  }
  auto table = [&](const char* title, const std::vector<PairEvaluation>& evals) {
    if (evals.empty()) return;
    out += std::string(title) + "\n";
    std::snprintf(line, sizeof line, "%-28s %-8s %9s %12s %12s\n", "recording", "pair", "samples",
                  "MAE_before", "MAE_after");
    out += line;
    for (const auto& e : evals) {
      std::string rec =
          e.recording.size() > 28 ? "…" + e.recording.substr(e.recording.size() - 26) : e.recording;
      std::snprintf(line, sizeof line, "%-28s %-8s %9zu %10.3fcm %10.3fcm\n", rec.c_str(),
                    e.pair.c_str(), e.before.count, 100 * e.before.mae_m, 100 * e.after.mae_m);
      out += line;
    }
    const MaeSummary b = summarize(evals, false), a = summarize(evals, true);
    std::snprintf(line, sizeof line, "mean MAE %.3f cm -> %.3f cm, max MAE %.3f cm -> %.3f cm\n",
                  100 * b.mean_m, 100 * a.mean_m, 100 * b.max_m, 100 * a.max_m);
    out += line;
  };
  table("training recordings:", r.training);
  table("validation recordings:", r.validation);
  for (const auto& w : r.warnings) out += "warning: " + w + "\n";
  if (r.cancelled) out += "interrupted: the weights are the best found so far\n";
  return out;
}

}  // namespace metrack::io
