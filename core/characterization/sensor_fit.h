#pragma once
// Fitting the peak-filter sensor model to a measured transfer function (paper
// 2.2, Figure 3, Table A1; docs/dev/architecture.md#characterization). The model is Zoelzer's peak
// filter used as a resonance, H_s = 10^(G/20) P(fc, fb, -G) (core/dsp/sensor_model.h;
// U. Zoelzer, DAFX 2nd ed., 2.3.2), fitted in three stages, each scored by the
// mean absolute dB error over the bins in 7.4-7.7 kHz between the measured
// curve normalized to its peak and the model (0 dB at fc):
//   1. band-pass fit: peak -> f0, -3 dB width -> df0, G0 = lowest normalized
//      level in the fit band (the paper's initial values);
//   2. the paper's exhaustive sweep: f0 +- 3 Hz (0.1 Hz), df0 +- 6 Hz (0.1 Hz,
//      non-positive widths skipped), G0 - 15 dB .. G0 (1 dB): 118,096 candidates;
//   3. a continuous local refinement (Nelder-Mead) from the sweep optimum, by
//      default of (fb, G) with fc held at the measured peak (FitConfig::pin_center).
// Then the peak sensitivity S (V/T, the fitted model's level at fc, with the
// overall level fitted over many bins) and the residual phase at each carrier
// after the fitted equalizer (the rig's carrier_phase_deg,
// docs/dev/architecture.md#element-phases).
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/dsp/sensor_model.h"
#include "core/dsp/welch.h"

namespace metrack::characterization {

// The spectral estimates characterization is built on (core/dsp/welch.h, which
// the live spectra use too).
using dsp::TransferEstimate;
using dsp::Welch;
using dsp::WelchConfig;
using dsp::WindowKind;

// Which magnitude estimate the fit uses. The paper (eq. 1) uses the
// ratio of amplitude spectral densities; the H1 estimator |S_yv|/S_vv is immune
// to noise on the ME channel (which only adds variance) and is the choice when
// the sensor's own noise is not far below the stimulus off resonance.
enum class MagnitudeSource { kAsdRatio, kTransferFunction };

// Over which bins the overall level (hence S) is fitted.
enum class LevelFit {
  kFitBand,     // all bins of the fit band (7.4-7.7 kHz)
  kPeakRegion,  // bins within +-level_half_width_bandwidths * fb of fc (the peak's own shape)
};

struct FitConfig {
  // Cost band (paper: "the relevant spectrum from 7.4 kHz to 7.7 kHz").
  double fit_low_hz = 7400.0;
  double fit_high_hz = 7700.0;
  // The resonance must lie here (paper: first bending mode at 7.4-7.8 kHz)...
  double resonance_low_hz = 7300.0;
  double resonance_high_hz = 7900.0;
  // ...and is searched as the largest response here (inside the stimulus band)
  // standing at least min_prominence_db above the median response there.
  double search_low_hz = 6500.0;
  double search_high_hz = 8500.0;
  double min_prominence_db = 10.0;
  // Fewer Welch segments than this: the sweep is too short to resolve the resonance.
  std::size_t min_segments = 4;

  // Sweep grid around the band-pass fit (paper 2.2).
  double sweep_fc_half_range_hz = 3.0;
  double sweep_fc_step_hz = 0.1;
  double sweep_fb_half_range_hz = 6.0;
  double sweep_fb_step_hz = 0.1;
  double sweep_gain_range_db = 15.0;
  double sweep_gain_step_db = 1.0;
  bool refine = true;
  // Refine with fc held at the measured resonance (the interpolated peak),
  // fitting fb and G. The peak model is symmetric about fc while a physical
  // resonator's skirts are not (its feed-through adds to the resonance below
  // fc and subtracts above): a free fc drifts by up to ~2 Hz to trade the
  // peak for the skirts, and S with it. The peak itself is measured directly
  // and to a small fraction of a bin.
  bool pin_center = true;

  MagnitudeSource magnitude = MagnitudeSource::kAsdRatio;
  LevelFit level_fit = LevelFit::kPeakRegion;
  double level_half_width_bandwidths = 0.25;
  // Residual phase: a straight line through the complex H*Eq over +-this
  // around each carrier, evaluated at the carrier (smooths the bin noise and
  // serves carriers between bins alike).
  double phase_half_width_hz = 1.0;
};

// The measured curve the cost compares against: the fit band's bins, level in
// dB relative to the measured peak.
struct MeasuredCurve {
  double sample_rate_hz = 48000.0;
  std::vector<double> frequency_hz;
  std::vector<double> level_db;
};

// Mean |dB error| of the model s against the curve (exact, double precision).
double fit_cost_db(const MeasuredCurve& curve, const dsp::SensorResponse& s);

struct BandpassFit {
  double center_frequency_hz = 0.0;  // the peak: vertex of a parabola fitted in dB to its top
  double bandwidth_hz = 0.0;         // between the interpolated -3 dB crossings
  double lower_3db_hz = 0.0, upper_3db_hz = 0.0;
  double min_level_db = 0.0;       // G0: lowest level relative to the peak in the fit band
  double peak_frequency_hz = 0.0;  // the largest bin
  double peak_db = 0.0;            // 20 log10 |H| at the vertex (the normalization)
  double peak_magnitude = 0.0;     // the same as a ratio (V/T for a transfer function)
};

// Throws metrack::Error when no resonance lies inside the resonance range.
BandpassFit bandpass_fit(std::span<const double> frequency_hz, std::span<const double> magnitude,
                         const FitConfig& config);

struct SweepGrid {
  double center_frequency_hz = 0.0;  // f0
  double bandwidth_hz = 0.0;         // df0
  double gain_db = 0.0;              // G0 (the top of the gain range)
  double fc_half_range_hz = 3.0, fc_step_hz = 0.1;
  double fb_half_range_hz = 6.0, fb_step_hz = 0.1;
  double gain_range_db = 15.0, gain_step_db = 1.0;

  int fc_steps() const;    // per side
  int fb_steps() const;    // per side
  int gain_count() const;  // 16 for the paper's grid
  // Candidate values, exactly as both the fast sweep and any reference use them.
  double fc(int i) const { return center_frequency_hz + i * fc_step_hz; }  // i in -n..n
  double fb(int j) const { return bandwidth_hz + j * fb_step_hz; }         // j in -n..n
  double gain(int k) const { return gain_db - gain_range_db + k * gain_step_db; }
};

struct SweepResult {
  dsp::SensorResponse best;
  double cost_db = 0.0;        // exact cost of `best`
  std::size_t candidates = 0;  // evaluated (non-positive widths skipped)
  std::size_t rechecked = 0;   // re-evaluated exactly near the fast optimum
  bool on_grid_edge = false;   // the optimum lies on the grid's boundary
};

// The exhaustive sweep. Candidates are scored in single precision with a fast
// vectorized log2 (|error| < 1.6e-5 in log2, i.e. < 5e-5 dB per evaluation,
// measured over the full float range used); every candidate whose fast score
// lies within a margin (>= 2e-3 dB, ten times the worst-case bound of the
// fast score's error, see sensor_fit.cpp) of the fast minimum is re-scored
// exactly and the exact minimum is returned, so the result is the exact
// exhaustive sweep's optimum (ties broken by the lowest fc, then fb, then gain index).
SweepResult exhaustive_sweep(const MeasuredCurve& curve, const SweepGrid& grid);

struct RefineOptions {
  bool pin_center = true;  // hold fc at start's fc, refine (fb, G); else (fc, fb, G)
  double min_gain_db = -std::numeric_limits<double>::infinity();
  double max_gain_db = 0.0;
};

// Nelder-Mead with the exact cost, started at `start`, inside the options'
// bounds. Never returns a worse model than `start` (if start is feasible).
dsp::SensorResponse refine_fit(const MeasuredCurve& curve, const dsp::SensorResponse& start,
                               const RefineOptions& options);

struct StageFit {
  dsp::SensorResponse response;
  double error_db = 0.0;  // mean |dB error| over the fit band (Figure 3's MAE)
};

struct SensorFit {
  StageFit bandpass, sweep, refined;  // refined == sweep when refinement is off
  dsp::SensorResponse response;       // the final model (refined)
  double sensitivity_v_per_t = 0.0;   // peak sensitivity S: the fitted model's level at fc
  BandpassFit bandpass_detail;
  std::size_t segments = 0;
  std::size_t fit_bins = 0;
  std::size_t sweep_candidates = 0;
  std::size_t sweep_rechecked = 0;

  // Fit quality of the final model over the fit band (dB, with S applied).
  double max_abs_error_db = 0.0;
  double rms_error_db = 0.0;
  double level_error_db = 0.0;  // mean |dB error| of S*|H_s| against |H| over the level-fit bins
  // Coherence over the fit band.
  double mean_coherence = 0.0;
  double min_coherence = 0.0;

  // Per carrier (in the order given).
  std::vector<double> carrier_hz;
  std::vector<double> carrier_phase_rad;    // angle of H * Eq: the rig's carrier_phase
  std::vector<double> carrier_residual_db;  // 20 log10 |H * Eq| / S: flatness after equalizing
  std::vector<double> carrier_coherence;

  // What a lab engineer should look at (empty when all is well): a poor
  // model fit, a sweep optimum on the grid's edge, low coherence, carriers
  // the equalizer leaves more than 1 dB off flat.
  std::vector<std::string> warnings;

  // The fit band's curves for plotting (Figure 3): measured and models, dB re. peak.
  MeasuredCurve measured;
  std::vector<double> bandpass_db, sweep_db, refined_db;
};

// The whole fit from a transfer estimate. Throws metrack::Error (message naming
// the problem) for too few segments, a silent reference in the fit band, or no
// resonance inside the resonance range.
SensorFit fit_sensor(const TransferEstimate& transfer, const FitConfig& config,
                     std::span<const double> carriers_hz);

}  // namespace metrack::characterization
