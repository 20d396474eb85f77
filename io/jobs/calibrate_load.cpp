// Loading the recordings of a calibration (io/jobs/calibrate.h): the field ratios
// of a recording or a session, its reference and its time alignment, the specs
// that name them, several loaded at once.
#include "io/jobs/calibrate.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "core/pipeline.h"
#include "core/stream_processor.h"
#include "io/audio_file.h"
#include "io/record/raw_sample_reader.h"
#include "io/reference_tsv.h"
#include "io/rig_json.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_reference.h"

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
  if (read_lsl_reference(session_path)) {
    // The LSL time stamps aligned it; cross-correlation checks them (decision 0042).
    rec.reference_from_lsl = true;
    std::vector<calibration::TimeSeries> me, reference;
    // The pairs that have both an estimate and a reference in enough frames (a wand
    // moves one pair; the others would only dilute the overlap the search requires).
    const calibration::AlignmentOptions options;
    for (const PairSeries& p : rec.pairs) {
      std::vector<double> d = pair_distances(p, nullptr);
      std::size_t both = 0;
      for (std::size_t n = 0; n < d.size(); ++n) both += std::isfinite(d[n]) && std::isfinite(p.truth_m[n]);
      if (both < options.min_overlap) continue;
      me.push_back({p.time_s, std::move(d)});
      reference.push_back({p.time_s, p.truth_m});
    }
    try {
      if (me.empty())
        throw Error("no pair has an estimate and a reference in " + std::to_string(options.min_overlap) + " frames");
      rec.lsl_check = calibration::align_reference(me, reference, options);
    } catch (const Error& e) {
      rec.lsl_check_error = e.what();
    }
  }
  return rec;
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

}  // namespace metrack::io
