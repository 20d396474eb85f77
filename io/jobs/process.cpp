#include "io/jobs/process.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "core/distance.h"
#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "core/estimator/spectral_wiener.h"
#include "core/field.h"
#include "core/frame_time.h"
#include "core/pair_distance.h"
#include "core/pose.h"
#include "core/stream_processor.h"
#include "io/audio_file.h"
#include "io/calibration_json.h"
#include "io/distances_tsv.h"
#include "io/output_file.h"
#include "io/pose_tsv.h"
#include "io/record/session_replay.h"
#include "io/record/raw_sample_reader.h"
#include "io/rig_json.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

namespace {
constexpr SampleIndex kChunkFrames = 48000 / 4;  // 0.25 s per read
}

ProcessReport run_process(const ProcessOptions& o, const JobContext& job) {
  ProcessReport report;
  if (o.phases != "offline" && o.phases != "live")
    throw Error("--phases " + o.phases + ": must be offline or live");
  RawSampleReader audio(o.audio_path, o.session_path, "re-process");
  if (audio.is_characterization_session())
    throw Error(audio.origin() +
                ": a characterization session (one element's Helmholtz-coil sweep), not a "
                "tracking recording; `characterize --session` refits it");
  const std::vector<std::string> inputs = {o.rig_path, audio.origin(), o.calibration_path};
  // Refuse unusable outputs before any work.
  OutputFile out(o.out_path, inputs, o.force, FileKind::kTsv, "--out");
  std::optional<OutputFile> pose_out;
  if (!o.pose_out_path.empty()) {
    if (same_path(o.pose_out_path, o.out_path))
      throw Error("--pose-out " + o.pose_out_path + ": the same file as --out");
    pose_out.emplace(o.pose_out_path, inputs, o.force, FileKind::kTsv, "--pose-out");
  }
  if (o.rig_path.empty() && !audio.is_session())
    throw Error("process: --rig is required with --audio");
  const Rig rig =
      o.rig_path.empty() ? audio.session_rig() : read_rig_file(o.rig_path, &report.warnings);
  const std::string rig_origin = o.rig_path.empty() ? audio.origin() + ":/rig_json" : o.rig_path;
  check_audio_matches_rig(audio.info(), audio.origin(), rig, rig_origin);
  check_long_enough(audio.info(), audio.origin(), rig);
  if (!o.estimator.empty()) estimator::parse_estimator(o.estimator);  // names a bad value first
  // A session recorded with a calibration is re-processed with it unless
  // another is given: it then gives the distances it recorded.
  ResolvedCalibration cal =
      resolve_calibration(o.calibration_path, audio.session_calibration_json(),
                          audio.origin() + ":/calibration_json", rig, rig_origin);
  // A calibration is applied with the estimator it was trained with: it is
  // the default, and another is refused. Without one, a session's own
  // estimator is (offline, the precise one smooths zero-phase: ±0.43 s, not
  // the 53 ms a live run could take).
  const std::string session_estimator = audio.session_estimator();
  const std::string estimator_name = !o.estimator.empty()         ? o.estimator
                                     : cal.applied()              ? cal.estimator
                                     : !session_estimator.empty() ? session_estimator
                                                                  : "paper";
  if (cal.applied() && cal.estimator != estimator_name)
    throw Error("--estimator " + estimator_name + ": " + cal.origin +
                " was trained with --estimator " + cal.estimator +
                ", and a calibration is applied with the estimator it was trained with");
  const bool precise = estimator::parse_estimator(estimator_name) == estimator::Estimator::kPrecise;
  report.estimator = estimator_name;
  PipelineOptions options;
  options.input_channel_count = audio.info().channels;
  options.amplitude_slopes = precise;  // precise smooths the slope fit's ratios
  // Precise poses are the noise-weighted fit of the smoothed in-phase field
  // (docs/dev/architecture.md#pose-bound); the paper's stay the closed form.
  options.weighted_pose = precise;
  const double from_s = o.from_s.value_or(-std::numeric_limits<double>::infinity());
  const double to_s = o.to_s.value_or(std::numeric_limits<double>::infinity());
  if (std::isnan(from_s) || std::isnan(to_s) || (o.from_s && *o.from_s < 0.0))
    throw Error("process: --from and --to must be times >= 0 s");
  if (!(from_s <= to_s))
    throw Error("process: --from " + std::to_string(from_s) + " is after --to " +
                std::to_string(to_s));
  const double length_s = static_cast<double>(audio.info().frames) / audio.info().sample_rate_hz;
  if (o.from_s && *o.from_s >= length_s)
    throw Error(audio.origin() + ": --from " + std::to_string(*o.from_s) +
                " s is past the end of the recording (" + std::to_string(length_s) + " s)");
  const estimator::FieldSmootherOptions smoothing =
      estimator::offline_smoothing(rig.sample_rate_hz / rig.frame_size);
  // Precise filters each pair's whole series at the end (its spectral stage,
  // core/estimator/spectral_wiener.h): a range reads the whole recording, so
  // its rows are those of the whole run.
  options.first_sample = o.from_s && !precise ? seek_start_sample(*o.from_s, rig) : 0;
  if (options.first_sample > 0) audio.seek(options.first_sample);
  const int n_pairs = rig.pair_count();
  options.calibration = cal.pairs;
  report.warnings.insert(report.warnings.end(), cal.warnings.begin(), cal.warnings.end());
  if (!cal.rig_mismatch.empty()) report.warnings.push_back(cal.rig_mismatch);
  if (pose_out) {
    bool any = false;
    for (int a = 0; a < static_cast<int>(rig.actuators.size()); ++a)
      for (int s = 0; s < static_cast<int>(rig.sensors.size()); ++s)
        any |= rig_phases(rig, a, s).has_value();
    if (!any)
      throw Error("--pose-out: no pair of " + rig_origin +
                  " has absolute element phases (carrier_phase_deg of every element, from "
                  "characterization): a pose needs them");
  }

  FramePipeline pipeline(rig, options);
  const auto names = pair_names(rig);
  DistancesWriter writer(out.temp_path(), names);
  std::optional<PoseWriter> poses;
  if (pose_out) poses.emplace(pose_out->temp_path(), names);
  report.pairs.resize(n_pairs);
  for (int p = 0; p < n_pairs; ++p) report.pairs[p].name = names[p];
  report.clipped_frames.assign(options.input_channel_count, 0);
  report.nonfinite_frames.assign(options.input_channel_count, 0);
  std::vector<double> row(n_pairs);
  std::vector<const RelativePose*> pose_row(n_pairs, nullptr);
  // Precise: every full frame goes through each pair's smoother; its rows
  // come out delay_frames() later, with the time stamps kept meanwhile.
  std::vector<estimator::FieldSmoother> smoothers;
  std::vector<Eigen::Matrix3d> scales;
  std::vector<PairRatios> rotations;  // exp(-j phi) of a calibrated pair
  if (precise)
    for (int p = 0; p < n_pairs; ++p) {
      smoothers.emplace_back(smoothing);
      scales.push_back(pair_scale(rig, p / static_cast<int>(rig.sensors.size()),
                                  p % static_cast<int>(rig.sensors.size())));
      const auto& pc = options.calibration[static_cast<std::size_t>(p)];
      rotations.push_back(pc ? phase_rotation(pc->phase_rad) : PairRatios{});
    }
  // Precise poses: from the smoothed ratios, for the pairs whose phases are
  // the rig's (absolute signs), as the pipeline poses a frame.
  std::vector<std::optional<PairRatios>> pose_rotations(static_cast<std::size_t>(n_pairs));
  std::vector<PairResult> smoothed_poses(static_cast<std::size_t>(n_pairs));
  if (precise && pose_out)
    for (int p = 0; p < n_pairs; ++p) {
      const int a = p / static_cast<int>(rig.sensors.size());
      const int s = p % static_cast<int>(rig.sensors.size());
      if (const auto phases = rig_phases(rig, a, s))
        pose_rotations[static_cast<std::size_t>(p)] = phase_rotation(*phases);
    }
  std::vector<double> pending_time;  // by smoothed frame index
  // Precise: every pair's whole series of smoothed and of unsmoothed
  // distances (the noise level), for the spectral stage at the end.
  std::vector<std::vector<double>> series(precise ? n_pairs : 0), raw_series(precise ? n_pairs : 0);
  std::vector<double> series_time;
  std::int64_t smoothed_frames = 0;
  const auto write_smoothed = [&](int p, std::int64_t f, const PairRatios& z, bool valid) {
    // What FramePipeline::evaluate (and calibrate's pair_distances) computes
    // from a frame's ratios, here from the smoothed ones.
    const auto& pc = options.calibration[static_cast<std::size_t>(p)];
    row[p] = !valid ? std::nan("")
                    : pair_distance(z, scales[p], rotations[static_cast<std::size_t>(p)],
                                    pc ? &pc->weights : nullptr);
    const auto& rotation = pose_rotations[static_cast<std::size_t>(p)];
    pose_row[p] = nullptr;
    // A pair posed with its rig phases is only posed so here (a calibration's
    // phases are not absolute, unless it has a pose map for the rig's phases:
    // docs/dev/architecture.md#pose-calibration): as FramePipeline::evaluate.
    if (valid && rotation && (report.pairs[p].phase_source == PhaseSource::kRig || (pc && pc->pose_map))) {
      // The pipeline's pose of these ratios: the weighted fit, each entry weighted by
      // the noise the probes measure now (it changes over seconds, the smoothing's
      // delay is 0.43 s).
      PairResult& pose = smoothed_poses[static_cast<std::size_t>(p)];
      pipeline.evaluate_ratios(p, z, pose);
      if (pose.pose_valid) pose_row[p] = &pose.pose;
    }
    series[static_cast<std::size_t>(p)].push_back(row[p]);
    if (p + 1 < n_pairs) return;
    const double t = pending_time[static_cast<std::size_t>(f - smoothed_frames)];
    series_time.push_back(t);
    if (t >= from_s && t <= to_s) {
      ++report.frames;
      if (poses) {
        poses->write(t, pose_row);
        report.pose_frames += std::any_of(pose_row.begin(), pose_row.end(),
                                          [](const RelativePose* q) { return q != nullptr; });
      }
    }
  };
  const auto after_row = [&] {
    ++smoothed_frames;
    pending_time.erase(pending_time.begin());
  };
  StreamProcessor stream(pipeline, [&](const FrameResult& r) {
    for (int c = 0; c < options.input_channel_count; ++c) {
      report.clipped_frames[c] += r.channel_clipped[c];
      report.nonfinite_frames[c] += r.channel_nonfinite[c];
    }
    if (precise && r.window_full) {
      pending_time.push_back(r.time_s);
      for (int p = 0; p < n_pairs; ++p) {
        const auto& pc = options.calibration[static_cast<std::size_t>(p)];
        raw_series[static_cast<std::size_t>(p)].push_back(
            r.pairs[p].valid
                ? pair_distance(r.pairs[p].ratio_fit, scales[p],
                                rotations[static_cast<std::size_t>(p)], pc ? &pc->weights : nullptr)
                : std::nan(""));
      }
      bool emitted = false;
      for (int p = 0; p < n_pairs; ++p)
        smoothers[p].push(r.pairs[p].ratio_fit, r.pairs[p].valid,
                          [&](std::int64_t f, const PairRatios& z, bool valid) {
                            write_smoothed(p, f, z, valid);
                            emitted = true;
                          });
      if (emitted) after_row();
    }
    if (!r.window_full || r.time_s < from_s || r.time_s > to_s) return;
    bool any_pose = false;
    for (int p = 0; p < n_pairs; ++p) {
      const PairResult& pr = r.pairs[p];
      row[p] = pr.valid ? pr.distance_m : std::nan("");
      pose_row[p] = pr.valid && pr.pose_valid ? &pr.pose : nullptr;
      any_pose |= pose_row[p] != nullptr;
      report.pairs[p].phase_source = pr.phase_source;
      if (pr.valid)
        ++report.pairs[p].valid;
      else
        ++report.pairs[p].invalid_by_reason[static_cast<int>(pr.reason)];
    }
    if (precise) return;  // its rows come from the smoothers
    writer.write(r.time_s, row);
    if (poses) poses->write(r.time_s, pose_row);
    report.pose_frames += any_pose;
    ++report.frames;
  });
  // The last sample a frame up to to_s needs: reading stops there.
  const double to_end_sample =
      std::isfinite(to_s) && !precise
          ? (to_s * rig.sample_rate_hz + 0.5 * (rig.matched_filter_length + 1) + rig.frame_size)
          : std::numeric_limits<double>::infinity();
  const SampleIndex end = static_cast<SampleIndex>(
      std::min(static_cast<double>(audio.info().frames), std::ceil(to_end_sample)));
  const SampleIndex total = std::max<SampleIndex>(end - options.first_sample, 1);
  std::vector<float> buffer(static_cast<std::size_t>(kChunkFrames) * audio.info().channels);
  SampleIndex done = 0;
  while (options.first_sample + done < end) {
    const SampleIndex got = audio.read(
        buffer.data(), std::min<SampleIndex>(kChunkFrames, end - options.first_sample - done));
    if (got <= 0) break;
    stream.push(std::span<const float>(buffer.data(),
                                       static_cast<std::size_t>(got) * audio.info().channels));
    done += got;
    job.progress(static_cast<double>(done) / total);
    if (job.stop_requested()) {
      report.cancelled = true;  // `out` and `pose_out` remove their temporary files
      return report;
    }
  }
  if (precise) {
    // The last frames: each pair's smoother yields them in the same order.
    std::vector<std::vector<std::pair<PairRatios, bool>>> tail(static_cast<std::size_t>(n_pairs));
    for (int p = 0; p < n_pairs; ++p)
      smoothers[p].finish([&](std::int64_t, const PairRatios& z, bool valid) {
        tail[static_cast<std::size_t>(p)].push_back({z, valid});
      });
    for (std::size_t k = 0; k < tail.front().size(); ++k) {
      for (int p = 0; p < n_pairs; ++p)
        write_smoothed(p, smoothed_frames, tail[static_cast<std::size_t>(p)][k].first,
                       tail[static_cast<std::size_t>(p)][k].second);
      after_row();
    }
    const estimator::SpectralWienerOptions spectral = estimator::offline_spectral(
        smoothing.frame_rate_hz, rig.matched_filter_length / rig.sample_rate_hz);
    for (int p = 0; p < n_pairs; ++p)
      series[static_cast<std::size_t>(p)] = estimator::spectral_wiener(
          series[static_cast<std::size_t>(p)], raw_series[static_cast<std::size_t>(p)], spectral);
    for (std::size_t k = 0; k < series_time.size(); ++k) {
      if (series_time[k] < from_s || series_time[k] > to_s) continue;
      for (int p = 0; p < n_pairs; ++p) row[p] = series[static_cast<std::size_t>(p)][k];
      writer.write(series_time[k], row);
    }
  }
  // A recording in which no pair ever gave an estimate is no result: its
  // channel map, its channel count or the rig file is most likely not this
  // recording's. Refused, so that no table of n/a passes for one (the
  // temporary output is removed).
  {
    std::int64_t estimates = 0, valid = 0;
    std::array<std::int64_t, kInvalidReasonCount> why{};
    for (const auto& p : report.pairs) {
      valid += p.valid;
      estimates += p.valid;
      for (int k = 0; k < kInvalidReasonCount; ++k) {
        why[static_cast<std::size_t>(k)] += p.invalid_by_reason[static_cast<std::size_t>(k)];
        estimates += p.invalid_by_reason[static_cast<std::size_t>(k)];
      }
    }
    if (estimates > 0 && valid == 0) {
      int most = 0;
      for (int k = 1; k < kInvalidReasonCount; ++k)
        if (why[static_cast<std::size_t>(k)] > why[static_cast<std::size_t>(most)]) most = k;
      throw Error(audio.origin() + ": no pair gave a valid estimate (" + std::to_string(estimates) +
                  " estimates, mostly \"" + to_string(static_cast<InvalidReason>(most)) +
                  "\"); the recording has " + std::to_string(options.input_channel_count) +
                  " channels and " + rig_origin + " uses " +
                  std::to_string(rig.required_input_channels()) +
                  ": check that the rig file and its channel map are this recording's");
    }
  }
  writer.close();
  if (poses) poses->close();
  out.commit();
  if (pose_out) pose_out->commit();
  report.duration_s =
      static_cast<double>(pipeline.samples_processed() - options.first_sample) / rig.sample_rate_hz;
  return report;
}

std::vector<std::string> describe_problems(const ProcessReport& r) {
  std::vector<std::string> out;
  for (std::size_t c = 0; c < r.clipped_frames.size(); ++c)
    if (r.clipped_frames[c] > 0)
      out.push_back("input channel " + std::to_string(c) + ": clipping in " +
                    std::to_string(r.clipped_frames[c]) + " frames");
  for (std::size_t c = 0; c < r.nonfinite_frames.size(); ++c)
    if (r.nonfinite_frames[c] > 0)
      out.push_back("input channel " + std::to_string(c) + ": NaN or Inf samples in " +
                    std::to_string(r.nonfinite_frames[c]) + " frames");
  for (const auto& p : r.pairs) {
    std::ostringstream s;
    bool any = false;
    for (int reason = 2; reason < kInvalidReasonCount; ++reason)
      if (p.invalid_by_reason[reason] > 0) {
        s << (any ? ", " : "") << p.invalid_by_reason[reason] << " "
          << to_string(static_cast<InvalidReason>(reason));
        any = true;
      }
    if (any) out.push_back(p.name + ": estimates written as n/a: " + s.str());
  }
  return out;
}

}  // namespace metrack::io
