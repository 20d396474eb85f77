#pragma once
// FramePipeline: one frame of raw input in, one FrameResult out. The single
// frame-by-frame engine behind live acquisition, replay and the offline CLI
// (docs/dev/architecture.md#signal-model). Per frame:
//   1. scale to volts, flag NaN/Inf (replaced by 0 so no filter state is
//      poisoned) and clipping per input channel;
//   2. equalize every element channel with the inverse sensor model (double);
//   3. matched filters: element channels at every carrier, shunts at their
//      coil's carrier -> X_ij, I_j (global sample phase);
//   4. per pair: z = X/I, signed normalized field matrix, distance
//      (calibrated where a calibration is given), phase health, pose where the
//      phases are absolute (from the rig).
//
// Lifecycle: construct from a validated rig (allocates all state) ->
// process_frame() for consecutive frames (never allocates, never throws) ->
// learned_phases() (data-estimated element phases, for a second offline pass).
// Not thread safe: one pipeline belongs to one thread at a time.
#include <complex>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/distance.h"
#include "core/dsp/biquad.h"
#include "core/dsp/matched_filter_bank.h"
#include "core/field.h"
#include "core/phase_estimator.h"
#include "core/calibration/pose_calibration.h"
#include "core/pose.h"
#include "core/pose_bound.h"
#include "core/rig.h"
#include "core/units.h"

namespace metrack {

// Where a pair's element phases phi come from, in this order
// (docs/dev/architecture.md#element-phases).
enum class PhaseSource : std::uint8_t {
  kCalibration,  // stored by the calibration being applied
  kRig,          // carrier_phase_deg of every element (characterization): absolute signs
  kData,         // estimated from this recording (fixed, or learned live)
};
const char* to_string(PhaseSource s);

// Why an estimate is missing (n/a in the outputs).
enum class InvalidReason : std::uint8_t {
  kNone,
  kWindowFilling,  // fewer than L samples so far
  kNonFinite,      // NaN or Inf on a channel of the pair within the window
  kClipping,       // a channel of the pair reached full scale within the window
  kCoilSilent,     // a coil current below kMinCoilCurrentA
  kNoSignal,       // field matrix zero
  // The checks of docs/dev/architecture.md#validity, in this order:
  kNoiseOnly,   // the field matrix does not stand above its noise
  kNotDipole,   // the field matrix lacks a dipole field's structure
  kOutOfRange,  // the distance lies beyond PipelineOptions::max_range_m
};
inline constexpr int kInvalidReasonCount = 9;  // one past the last InvalidReason
const char* to_string(InvalidReason r);

struct PairCalibration {
  PairWeights weights = identity_weights();
  Eigen::Matrix3d phase_rad = Eigen::Matrix3d::Zero();  // [element][coil]
  // The orientation calibration (core/calibration/pose_calibration.h), learnt against the
  // reference's poses: applied to the field before the pose where the rig's phases are
  // absolute (then the pose is the rig's, and the distance stays this calibration's).
  std::optional<calibration::PoseMap> pose_map;
};

struct PipelineOptions {
  // Channels of the recording or device (>= rig.required_input_channels()).
  int input_channel_count = 0;
  // Per pair (actuator-major): applied calibration, or none.
  std::vector<std::optional<PairCalibration>> calibration;
  // Per pair: phases estimated beforehand from this recording (offline pass 1).
  std::vector<std::optional<Eigen::Matrix3d>> data_phases_rad;
  // Live phase learning: frames of strong signal after which phi is held;
  // 0 = never hold (accumulate over the whole recording, offline pass 1).
  int phase_learning_frames = 938;  // ~10 s at 93.75 Hz
  // A frame counts as strong signal for a pair when its sign-free distance is
  // at most this (the calibration's training range, the paper's 0.6 m).
  double strong_signal_range_m = 0.6;
  // Also fit every window's carriers jointly with linear amplitude trends
  // (MatchedFilterBank's amplitude_slopes) and give each pair's ratios from
  // that fit in PairResult::ratio_fit: the precise estimator's input. The
  // paper's ratios and every distance are unchanged.
  bool amplitude_slopes = false;
  // The pose of a pair with absolute phases (from the rig): false, the closed form from the
  // signed magnitudes (core/pose.h); true, the noise-weighted fit of the in-phase field, each
  // entry weighted by its own noise from the probes (core/estimator/pose_fit.h,
  // docs/dev/architecture.md#pose-bound). Distances are unchanged.
  bool weighted_pose = false;
  // Validity (docs/dev/architecture.md#validity): a pair's field matrix must
  // stand this far above its noise (signal plus noise over noise), measured by
  // two noise probes beside the carrier band.
  double min_snr_db = 5.0;
  // A dipole field's rows and columns each carry 1/6 to 2/3 of its energy
  // (|theta| rows are 1 + 3 cos^2 of the element's angle to the line of sight,
  // out of 6); imperfections widen that by this factor either way.
  double dipole_tolerance = 3.0;
  // Farther than this is not a distance the rig measures (its field there is
  // ~1e-3 of its field at 20 cm).
  double max_range_m = 2.0;
  // |sample| at or above this fraction of full scale counts as clipped.
  double clip_level = 0.9999;
  // The sample index of the first sample given (a replay that starts part-way
  // into a recording): the carriers' phasors are evaluated at the recording's
  // own sample index, and every result's end and time_s are the recording's.
  // The window fills again from this sample (core/frame_time.h,
  // seek_start_sample, says how early to start).
  SampleIndex first_sample = 0;
};

struct PairResult {
  bool valid = false;
  InvalidReason reason = InvalidReason::kWindowFilling;
  int reason_channel = -1;  // input channel (or coil index for kCoilSilent)
  double distance_m = 0.0;  // calibrated where a calibration applies
  double distance_uncalibrated_m = 0.0;
  PairRatios ratio{};      // z = X/I in V/A
  PairRatios ratio_fit{};  // the same from the slope fit (amplitude_slopes), else zero
  // The field matrix over its noise, in dB (signal plus noise over noise;
  // +inf without noise; NaN when an earlier check failed).
  double snr_db = std::numeric_limits<double>::quiet_NaN();
  SignedField field;       // theta (before weights), phase health
  PhaseSource phase_source = PhaseSource::kData;
  bool phase_settled = false;  // false while phi is still being learned
  bool pose_valid = false;     // only with absolute phases (rig)
  RelativePose pose;
  bool pose_calibrated = false;  // the calibration's pose map was applied
  PoseQuality pose_quality;      // where pose_valid: the bound and the error estimate
};

struct FrameResult {
  SampleIndex end = 0;  // one past the window's last sample
  double time_s = 0.0;  // (end - (L+1)/2) / fs: mean sample time of the window
  bool window_full = false;
  std::vector<PairResult> pairs;                       // actuator-major
  std::vector<std::complex<double>> coil_current_a;    // phasor (peak amplitude) per coil
  std::vector<std::complex<double>> element_phasor_v;  // [element * K + carrier], equalized volts
  std::vector<std::uint8_t> channel_clipped;           // per input channel, within this frame
  std::vector<std::uint8_t> channel_nonfinite;         // per input channel, within this frame
  // Per element (rig order): the noise floor near the carriers, as the RMS
  // amplitude of an equalized phasor in volts (a running mean over ~0.7 s of
  // the two noise probes); 0 before the first full window.
  std::vector<double> element_noise_v;
};

inline constexpr double kMinCoilCurrentA = 1e-3;

class FramePipeline {
 public:
  FramePipeline(const Rig& rig, PipelineOptions options);

  // An empty result of the right shape, to be passed to process_frame.
  FrameResult make_result() const;

  // frame: frame_size x input_channel_count samples, interleaved, in units of
  // full scale (what audio files and devices deliver).
  void process_frame(const float* interleaved, FrameResult& out);
  void process_frame(const double* interleaved, FrameResult& out);

  SampleIndex samples_processed() const { return next_start_; }
  const Rig& rig() const { return rig_; }
  int frame_size() const { return rig_.frame_size; }
  int input_channel_count() const { return options_.input_channel_count; }

  // Phases learned from the data so far, per pair (for pairs whose phases come
  // from the data).
  std::vector<Eigen::Matrix3d> learned_phases() const;

  // Step 4 again for pair `index` from other ratios than the frame's own, with
  // the pair's current phases and calibration: the precise estimator's values
  // from smoothed ratios (core/estimator/live_precise.h). Sets the field, both
  // distances, the pose where the phases are absolute, and validity; leaves
  // the rest of `r` (the frame's own reason, ratios and phase state).
  void evaluate_ratios(int index, const PairRatios& z, PairResult& r) const;
  // The estimators themselves (to pool several recordings, e.g. calibration).
  const std::vector<PhaseEstimator>& phase_estimators() const { return estimators_; }

 private:
  struct PairSetup {
    int actuator = 0, sensor = 0;
    int element_slot[3] = {0, 0, 0};       // into the element channel group
    int coil_slot[3] = {0, 0, 0};          // global coil index
    int carrier_slot[3] = {0, 0, 0};       // carrier index of each coil
    int channels[6] = {0, 0, 0, 0, 0, 0};  // input channels used: 3 elements, 3 shunts
    Eigen::Matrix3d scale;                 // 2 pi / (mu0 K_j S_i)
    Eigen::Matrix3d phase_rad;             // current phi
    PairRatios rotation{};                 // exp(-j phi), kept with phase_rad
    Eigen::Matrix3d prior_rad;             // mechanical prior, for data estimates
    PhaseSource source = PhaseSource::kData;
    bool learning = false;  // phi from the data and not yet held
    std::optional<PairWeights> weights;
    // The pose: with the rig's absolute phases (pose_rotation = exp(-j phi_rig)), mapped by
    // the calibration's pose map where it has one.
    bool pose_absolute = false;
    PairRatios pose_rotation{};
    std::optional<calibration::PoseMap> pose_map;
    Eigen::Matrix3d noise_shape;  // sigma_ij^2 = probe power_i * shape_ij / |I_j|^2
  };

  template <typename Sample>
  void ingest(const Sample* interleaved, FrameResult& out);
  void evaluate(FrameResult& out);
  // Step 4's last part for one pair: signed field, distances, pose, validity.
  void set_estimates(const PairSetup& p, const PairRatios& z, double unsigned_distance_m,
                     PairResult& r) const;

  Rig rig_;
  PipelineOptions options_;
  int element_count_ = 0, coil_count_ = 0, carrier_count_ = 0;
  bool elements_contiguous_ = false;
  std::vector<int> element_channel_;  // input channel per element slot
  std::vector<int> shunt_channel_;    // input channel per coil
  std::vector<double> carriers_hz_;
  std::vector<dsp::BiquadCoefficients> eq_coeffs_;
  // Equalizer state and coefficients as structure of arrays: the sample loop
  // runs across elements so the compiler vectorizes it.
  std::vector<double> b0_, b1_, b2_, a1_, a2_, s1_, s2_, s1_saved_, s2_saved_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> raw_elements_, equalized_;
  Eigen::MatrixXd currents_;  // channel-major: each coil's samples contiguous
  dsp::MatchedFilterBank bank_;
  std::vector<PairSetup> pairs_;
  std::vector<PhaseEstimator> estimators_;
  std::vector<SampleIndex> last_bad_nonfinite_, last_bad_clip_;  // per input channel
  // Noise probes: bank carriers [carrier_count_, carrier_count_ + probe_count_).
  int probe_count_ = 0;
  std::vector<double> noise_power_v2_;  // per element: running mean of |probe|^2
  long noise_frames_ = 0;               // frames in that mean (capped)
  // Validity of one pair's frame (docs/dev/architecture.md#validity); sets
  // r.snr_db, returns kNone or the first check that fails.
  InvalidReason check_signal(const PairSetup& p, const PairRatios& z, const std::complex<double>* current,
                             double distance_m, PairResult& r) const;
  void update_noise_floor();
  SampleIndex next_start_ = 0;
};

// Which element phases a pair gets from a rig (kRig if every element of the
// sensor has carrier_phase_deg), as a [element][coil] matrix.
std::optional<Eigen::Matrix3d> rig_phases(const Rig& rig, int actuator, int sensor);
// scale_ij = 2 pi / (mu0 K_j S_i): |z| to 1/r^3 (docs/dev/architecture.md#signed-field-matrix).
Eigen::Matrix3d pair_scale(const Rig& rig, int actuator, int sensor);
// The residual phase a mechanical resonator with the rig's parameters would
// show at each carrier: the prior that resolves data-estimated phases mod pi.
Eigen::Matrix3d pair_phase_prior(const Rig& rig, int actuator, int sensor);

}  // namespace metrack
