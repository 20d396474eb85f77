#pragma once
// The precise estimator's offline spectral stage (docs/dev/architecture.md#the-precise-estimator):
// a zero-phase Wiener filter of one pair's distance series, from the series' own spectrum.
//
// Why: the 8 Hz field smoothing (field_smoother.h) must pass every harmonic
// of gait up to ~5 Hz, so it keeps all the noise below 8 Hz, also between the
// harmonics and all of it when nothing moves. A recording's spectrum shows
// where the motion is: gait's lines, a wand's band, a static posture's 0 Hz.
// Where the series has no more power than its noise, the filter takes it out.
//
// The noise: the 40 ms matched filter gives frame-series noise of spectrum
// S(f) = sum_j sinc^2((f + j fr) T) (the box's response, aliased at the frame
// rate fr), shaped by the smoothing's |H(f)|^2. Its level comes from the
// unsmoothed series (the same frames' distances from unsmoothed ratios) in a
// band where nothing moves (10-20 Hz): the median of |X_raw|^2 / S there
// over 0.4549 (a bin of the mirrored series' cosine transform is chi-square
// with one degree of freedom). Measured on the simulator: the slope fit's
// noise rises above ~20 Hz faster than S; a 15-35 Hz band overestimated the
// noise and took signal too (gait, noise only, 1 m/s: 0.197 cm against 0.164
// with 10-20 Hz). On
// noiseless data that level is ~0 and the filter passes everything.
//
// The filter: W(f) = max(0, 1 - N(f) / P(f)), P the series' periodogram
// averaged over +-3 bins, W(0) = 1 (the mean is kept). Zero phase over the
// whole series at once: mirrored (so that its ends meet), n/a frames
// interpolated for the transform and n/a again after it. Memory and time:
// a few transforms of twice the series (an hour of one pair: ~20 MB, ~0.2 s).
// Core: no I/O, no threads (Eigen's FFT, no global planner).
#include <vector>

#include "core/estimator/field_smoother.h"

namespace metrack::estimator {

struct SpectralWienerOptions {
  double frame_rate_hz = 93.75;
  double window_s = 0.04;  // the matched filter's length L / fs
  // The field smoothing's taps (symmetric, centred): |H(f)|^2 shapes the noise.
  std::vector<double> smoother_taps;
  double noise_band_lo_hz = 10.0;  // no motion of a limb or a wand up there
  double noise_band_hi_hz = 20.0;
  int average_bins = 3;  // the periodogram averaged over +-3 bins
  int min_frames = 188;  // ~2 s: shorter series are returned as they are
};

// The options for the series of offline_smoothing (field_smoother.h) at a
// rig's frame rate and matched-filter length.
SpectralWienerOptions offline_spectral(double frame_rate_hz, double window_s);

// `smoothed`: a pair's distances after the field smoothing; `raw`: the same
// frames' distances from the unsmoothed ratios (the noise level). NaN marks
// an n/a frame; both have the same length. Returns the filtered series (NaN
// where `smoothed` is NaN); throws metrack::Error on a length mismatch.
std::vector<double> spectral_wiener(const std::vector<double>& smoothed,
                                    const std::vector<double>& raw,
                                    const SpectralWienerOptions& options);

}  // namespace metrack::estimator
