#pragma once
// Spatial calibration jobs (paper 2.3, docs/dev/architecture.md#calibration).
//
// A recording is run through the frame engine once; per pair it keeps the
// field ratios z = X/I of every frame, the time stamps, the reference
// distances, and the phase statistics. Everything a calibration needs follows
// from those with core's own functions (signed_field, calibrated_distance):
// pooled element phases, the signed field matrices, the training samples, and
// the distances under any calibration, without reading the audio again and
// bit-identical to what `process --calibration` computes.
//
// One file per step: calibrate_load.cpp (specs, recordings, reference
// alignment), calibrate_train.cpp (training, distances, evaluation),
// calibrate_set.cpp (calibration sets), calibrate_report.cpp (the text report),
// calibrate.cpp (run_calibrate, the whole run).
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/metrics.h"
#include "core/calibration/time_alignment.h"
#include "core/field.h"
#include "core/phase_estimator.h"
#include "core/reference.h"
#include "core/rig.h"
#include "io/calibration_json.h"
#include "io/jobs/job.h"
#include "io/session_h5/calibration_set.h"

namespace metrack::io {

struct PairSeries {
  std::string name;
  Eigen::Matrix3d scale = Eigen::Matrix3d::Zero();  // from the recording's rig
  Eigen::Matrix3d prior = Eigen::Matrix3d::Zero();
  std::vector<double> time_s;
  std::vector<PairRatios> ratio;
  // The same frames' ratios from the slope fit (PipelineOptions::
  // amplitude_slopes), which apply_estimator turns into the precise
  // estimator's; empty once applied, and in a calibration set.
  std::vector<PairRatios> ratio_fit;
  // After apply_estimator("precise"): the slope fit's ratios before the
  // smoothing, whose distances give pair_distances' spectral stage its noise
  // level (core/estimator/spectral_wiener.h). Empty otherwise, and in a
  // calibration set (which then evaluates without that stage).
  std::vector<PairRatios> ratio_unsmoothed;
  double window_s = 0.0;  // the rig's matched filter, L / fs
  std::vector<std::uint8_t> valid;
  std::vector<double> truth_m;  // NaN where the reference has none
  PhaseEstimator phases;        // strong-signal frames of this recording
};

struct RecordingFields {
  std::string label;
  std::vector<PairSeries> pairs;  // the recording rig's pairs
  // The reference's time offset applied (a reference sample stamped t is
  // taken as ME time t + offset), and how it was found.
  double reference_offset_s = 0.0;
  std::optional<calibration::AlignmentResult> alignment;  // --align auto
  bool reference_stored = false;  // a session's own per-frame reference: no alignment
  // A session whose stored reference came live from an LSL stream (record
  // --lsl-reference, io/session_h5/session_reference.h): its LSL time stamps put it on
  // the session's clock, and cross-correlation (align_reference on the stored reference)
  // runs as a check only: lsl_check->offset_s is how far it would move the reference,
  // the disagreement. Without a check, lsl_check_error says why it could not run.
  bool reference_from_lsl = false;
  std::optional<calibration::AlignmentResult> lsl_check;
  std::string lsl_check_error;
  // Where it came from (a calibration set names it).
  std::string audio_path;      // the session or audio file
  std::string reference_path;  // empty for a session's stored reference
  std::string rig_json, rig_fingerprint;
  double duration_s = 0.0;
  std::string subject, task;  // a session's metadata
  // The optical reference as read, so that its time offset can be changed
  // (set_reference_offset); null for a session's stored reference or a set.
  std::shared_ptr<const ReferenceTrack> reference;
  std::vector<std::pair<int, int>> reference_nodes;  // per pair: its nodes in `reference`
  // The estimator the ratios are of: "paper" as collected, "precise" after
  // apply_estimator (then smoothed over frames).
  std::string estimator = "paper";
  const PairSeries* find(const std::string& pair) const;
};

// Turns the recording's ratios into those of `estimator` ("paper" or
// "precise"): precise takes every pair's slope-fit ratios, smoothed
// zero-phase (core/estimator/field_smoother.h, offline_smoothing). Nothing to
// do when the recording is of that estimator already; throws for precise ->
// paper (the paper's ratios are gone), for a recording without slope-fit
// ratios (a calibration set of the paper's estimator) or an unknown name.
void apply_estimator(RecordingFields& rec, const std::string& estimator);

// "stored", "auto", "given" or "none": how the recording's reference was put
// on the audio clock.
std::string alignment_name(const RecordingFields& rec);

// Estimates the reference's time offset (core/calibration/time_alignment.h:
// uncalibrated ME distances against reference distances) and applies it.
// Throws naming the problem (too little motion, overlap) or for a recording
// without its reference track; the recording is then unchanged.
void align_recording(RecordingFields& rec);

// Re-samples every pair's reference distances with a reference sample stamped
// t taken as ME time t + offset_s (an alignment overridden by hand). Throws for
// a recording without its reference track (a session, a calibration set).
void set_reference_offset(RecordingFields& rec, double offset_s);

// The pair whose reference distance varies most (the one to show on an
// alignment plot); empty when no pair has a reference.
std::string most_moving_pair(const RecordingFields& rec);

// Delivers up to `frames` interleaved frames; returns how many (0 at the end).
using SampleSource = std::function<SampleIndex(float* interleaved, SampleIndex frames)>;

// keep_pairs: the pairs whose series are kept (empty = all), to bound memory.
// A recording is read whole: `job` gets progress only (expected_frames > 0).
// slope_fit: also the precise estimator's ratios (ratio_fit, the carriers
// fitted with amplitude slopes; ~1.5x the DSP), which apply_estimator(
// "precise") needs; without, the paper's alone.
RecordingFields collect_fields(const Rig& rig, int channels, const SampleSource& source,
                               const std::string& label, double expected_frames = 0,
                               const JobContext& job = {},
                               const std::vector<std::string>& keep_pairs = {},
                               bool slope_fit = true);
// How each recording's optical reference is aligned in time with the audio
// (the motion-capture system's clock is not the audio interface's):
// "none" (its time stamps are taken as they are; the default, as before),
// "auto" (core/calibration/time_alignment.h, per recording) or a number of
// seconds applied to every recording.
struct ReferenceAlignment {
  enum class Mode { kNone, kAuto, kFixed } mode = Mode::kNone;
  double offset_s = 0.0;
};
// "none", "auto" or seconds ("0.137", "-0.64"); throws naming the value.
ReferenceAlignment parse_alignment(const std::string& text);

// A recording on disk (rig, audio, reference), with the checks of `process`
// and `evaluate`: the reference must overlap the recording. Its reference is
// aligned in time as `align` says. `audio_path` may be an acquisition session
// (a recording on hardware: its raw samples and own rig, the rig_path unused)
// with the optical reference its motion-capture system wrote.
RecordingFields read_recording(const std::string& rig_path, const std::string& audio_path,
                               const std::string& reference_path, const JobContext& job = {},
                               const ReferenceAlignment& align = {}, bool slope_fit = true);

// An acquisition session (metrack record) with its stored reference distances
// (a replay or the simulated rig's truth): its own rig, its raw samples
// re-processed, each frame's reference matched by time.
RecordingFields read_session_recording(const std::string& session_path, const JobContext& job = {},
                                       bool slope_fit = true);

// Element phases pooled over recordings, per pair name (docs/dev/architecture.md#element-phases).
std::map<std::string, Eigen::Matrix3d> pooled_phases(
    const std::vector<const RecordingFields*>& recs);

struct TrainOptions {
  std::string method = "paper-gd";  // paper-gd | lm
  double max_distance_m = 0.6;
  int threads = 2;
  std::stop_token stop;  // requested -> the descents stop, each pair keeps its best weights
  // Called after each finished pair with (pairs done, pairs total).
  std::function<void(int, int)> on_pair_done;
  // Called after every accepted iteration of a pair's descent with (pair,
  // iteration, cost in m^2), from the training threads (concurrently for
  // different pairs): the wizard's cost curves.
  std::function<void(const std::string&, int, double)> on_iteration;
  // The element phases to train with, per pair; empty = pooled from the
  // training recordings' phase statistics (a calibration set gives the ones
  // it was trained with, so that retraining it is exact).
  std::map<std::string, Eigen::Matrix3d> phases;
};

// What a training did besides its result: the phases used and every pair's
// cost after each iteration (a calibration set stores both).
struct TrainingTrace {
  std::map<std::string, Eigen::Matrix3d> phases;
  std::map<std::string, std::vector<double>> cost_curves_m2;
};

// Trains every pair that has at least 27 samples within range over all the
// training recordings; pairs with fewer are left out with a warning. Throws
// when no pair can be trained, or when the recordings are of different
// estimators; the calibration records theirs.
CalibrationFile train_calibration(const std::vector<const RecordingFields*>& training,
                                  const TrainOptions& options, std::vector<std::string>* warnings,
                                  TrainingTrace* trace = nullptr);

// Distances of one pair of a recording, uncalibrated (cal = nullptr) or under a
// calibration (pairs the calibration lacks stay uncalibrated). NaN for invalid frames.
// Of precise ratios (ratio_unsmoothed kept), through the spectral stage as
// `process --estimator precise` gives them.
std::vector<double> pair_distances(const PairSeries& series, const CalibrationFile* cal);

struct PairEvaluation {
  std::string recording, pair;
  calibration::PairErrorStats before, after;
};
// Before/after error statistics of each pair of each recording; `only_pairs`
// restricts the pairs (e.g. a wand recording's own pair).
std::vector<PairEvaluation> evaluate_recordings(const std::vector<const RecordingFields*>& recs,
                                                const CalibrationFile* cal, double max_distance_m,
                                                const std::vector<std::string>& only_pairs = {});

// Mean and max of the per-pair MAEs (the paper's Table 1 figures), before or after.
struct MaeSummary {
  double mean_m = 0.0, max_m = 0.0;
  std::size_t pairs = 0;
  std::string worst;
};
MaeSummary summarize(const std::vector<PairEvaluation>& evals, bool after);

struct CalibrateOptions {
  std::string rig_path;
  ReferenceAlignment align;
  // "AUDIO:REF", "RIG:AUDIO:REF" (a recording with a rig of its own),
  // "SESSION.h5" (an acquisition session with its stored reference) or
  // "SESSION.h5:REF" (a session recorded on hardware, its optical reference).
  std::vector<std::string> train, validate;
  // A calibration set (--set) to retrain instead of recordings: its training
  // and validation data, its phases; the rig is the set's.
  std::string set_path;
  TrainOptions train_options;
  // "paper" or "precise" (apply_estimator); empty: a set's own, else paper.
  // The calibration records it and is applied with it.
  std::string estimator;
  std::string out_path;
  std::string set_out_path;  // --set-out: the calibration set to write
  std::string operator_name;
  bool force = false;  // replace an existing --out / --set-out
};

// One recording of a run from its spec (see CalibrateOptions::train), with
// the recording checks of `process`; `rig_path` is the default rig.
bool is_session_spec(const std::string& spec);
RecordingFields load_recording(const std::string& spec, const std::string& rig_path,
                               const ReferenceAlignment& align, const JobContext& job = {},
                               bool slope_fit = true);
// Several recordings at once, `threads` at a time (each recording's DSP is
// sequential; recordings are independent): the wizard's and run_calibrate's
// loading. One result per spec, in order: its fields, or why it failed.
struct LoadedRecording {
  std::optional<RecordingFields> fields;
  std::string error;
};
std::vector<LoadedRecording> load_recordings(const std::vector<std::string>& specs,
                                             const std::string& rig_path,
                                             const ReferenceAlignment& align, int threads,
                                             const JobContext& job = {}, bool slope_fit = true);
// The files a spec names (inputs that an output must never replace).
std::vector<std::string> spec_files(const std::string& spec, const std::string& rig_path);

struct RecordingAlignment {
  std::string recording;
  double offset_s = 0.0;
  std::optional<calibration::AlignmentResult> alignment;  // auto only
  // A reference from LSL time stamps (RecordingFields::reference_from_lsl): offset_s is
  // 0, `alignment` the cross-correlation check (or empty, check_error saying why).
  bool from_lsl = false;
  std::string check_error;
};

// Above this disagreement between an LSL reference's time stamps and cross-correlation
// (about one frame) calibrate warns: a clock or a mapping may be wrong.
inline constexpr double kLslAlignmentWarnS = 0.010;

struct CalibrateReport {
  CalibrationFile calibration;
  TrainingTrace trace;
  std::vector<RecordingAlignment> alignments;  // --align auto or SECONDS: one per recording
  std::vector<PairEvaluation> training, validation;
  std::vector<std::string> warnings;
  bool cancelled = false;
};

// Trains on `train`, evaluates both lists (the steps of run_calibrate after
// loading; the wizard calls it on the recordings it holds). `fingerprint` is
// the rig's, stored in the calibration.
CalibrateReport calibrate_recordings(const std::vector<const RecordingFields*>& train,
                                     const std::vector<const RecordingFields*>& validate,
                                     const TrainOptions& options, const std::string& fingerprint,
                                     const JobContext& job = {});

// The calibration set of a finished training (SHA-256 of every file named).
CalibrationSet make_calibration_set(const CalibrateReport& report,
                                    const std::vector<const RecordingFields*>& train,
                                    const std::vector<const RecordingFields*>& validate,
                                    const TrainOptions& options, const std::string& rig_json,
                                    const std::string& operator_name);
// Writes it through io/output_file.h (temporary name, rename; never over an
// input; an existing file only when forced).
void write_calibration_set_file(const std::string& path, const CalibrationSet& set,
                                const std::vector<std::string>& inputs, bool force);
// A set's recordings as the training code holds them (without reference
// tracks: their alignment is fixed), training first.
std::vector<RecordingFields> recordings_of_set(const CalibrationSet& set,
                                               std::vector<bool>* is_validation);

CalibrateReport run_calibrate(const CalibrateOptions& options, const JobContext& job = {});
std::string format_calibrate_report(const CalibrateReport& report);

}  // namespace metrack::io
