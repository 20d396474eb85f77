#include "core/estimator/spectral_wiener.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include <unsupported/Eigen/FFT>

#include "core/error.h"

namespace metrack::estimator {
namespace {

constexpr double kChi2OneMedian = 0.45493642;  // median of chi-square(1) / its mean

// NaN frames linearly interpolated between their valid neighbours (held at
// the ends); false when fewer than two frames are valid.
bool fill_gaps(std::vector<double>& x) {
  std::vector<std::size_t> valid;
  for (std::size_t n = 0; n < x.size(); ++n)
    if (std::isfinite(x[n])) valid.push_back(n);
  if (valid.size() < 2) return false;
  for (std::size_t n = 0; n < valid.front(); ++n) x[n] = x[valid.front()];
  for (std::size_t n = valid.back() + 1; n < x.size(); ++n) x[n] = x[valid.back()];
  for (std::size_t k = 0; k + 1 < valid.size(); ++k) {
    const std::size_t a = valid[k], b = valid[k + 1];
    for (std::size_t n = a + 1; n < b; ++n)
      x[n] = x[a] + (x[b] - x[a]) * static_cast<double>(n - a) / static_cast<double>(b - a);
  }
  return true;
}

// The smallest 2^a 3^b 5^c >= n: kissfft is fast only for small factors.
std::size_t smooth_length(std::size_t n) {
  std::size_t best = 1;
  while (best < n) best *= 2;
  for (std::size_t p5 = 1; p5 < best; p5 *= 5)
    for (std::size_t p35 = p5; p35 < best; p35 *= 3) {
      std::size_t m = p35;
      while (m < n) m *= 2;
      best = std::min(best, m);
    }
  return best;
}

// x mirrored (x, reversed x) so that its ends meet, then held at x[0] up to
// m samples; minus its mean.
std::vector<double> extend(const std::vector<double>& x, std::size_t m, double mean) {
  std::vector<double> e(m, x.front() - mean);
  for (std::size_t n = 0; n < x.size(); ++n) {
    e[n] = x[n] - mean;
    e[2 * x.size() - 1 - n] = x[n] - mean;
  }
  return e;
}

double sinc(double x) {
  return x == 0.0 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x);
}

}  // namespace

SpectralWienerOptions offline_spectral(double frame_rate_hz, double window_s) {
  const FieldSmootherOptions s = offline_smoothing(frame_rate_hz);
  SpectralWienerOptions o;
  o.frame_rate_hz = frame_rate_hz;
  o.window_s = window_s;
  o.smoother_taps = lowpass_taps(s.cutoff_hz, s.frame_rate_hz, s.half_taps, s.kaiser_beta);
  return o;
}

std::vector<double> spectral_wiener(const std::vector<double>& smoothed,
                                    const std::vector<double>& raw,
                                    const SpectralWienerOptions& o) {
  if (smoothed.size() != raw.size())
    throw Error("spectral Wiener filter: " + std::to_string(smoothed.size()) +
                " smoothed distances but " + std::to_string(raw.size()) + " raw ones");
  std::vector<double> x = smoothed, xr = raw;
  if (static_cast<int>(x.size()) < o.min_frames || !fill_gaps(x) || !fill_gaps(xr)) return smoothed;
  const std::size_t n = x.size();
  const std::size_t m = smooth_length(2 * n);
  double mean = 0.0, mean_raw = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    mean += x[k];
    mean_raw += xr[k];
  }
  mean /= static_cast<double>(n);
  mean_raw /= static_cast<double>(n);

  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spectrum, spectrum_raw;
  fft.fwd(spectrum, extend(x, m, mean));
  fft.fwd(spectrum_raw, extend(xr, m, mean_raw));
  const std::size_t bins = m / 2 + 1;
  spectrum.resize(bins);  // Eigen gives all m; the rest mirrors these (real input)
  spectrum_raw.resize(bins);

  const double bin_hz = o.frame_rate_hz / static_cast<double>(m);
  std::vector<double> shape(bins), smoother_gain2(bins, 1.0);
  const int half = static_cast<int>(o.smoother_taps.size() / 2);
  for (std::size_t k = 0; k < bins; ++k) {
    const double f = static_cast<double>(k) * bin_hz;
    double s = 0.0;
    for (int j = -20; j <= 20; ++j) s += std::pow(sinc((f + j * o.frame_rate_hz) * o.window_s), 2);
    shape[k] = s;
    if (!o.smoother_taps.empty()) {
      double g = 0.0;
      for (int t = -half; t <= half; ++t)
        g += o.smoother_taps[static_cast<std::size_t>(t + half)] *
             std::cos(2.0 * std::numbers::pi * f * t / o.frame_rate_hz);
      smoother_gain2[k] = g * g;
    }
  }
  std::vector<double> ratio;
  for (std::size_t k = 0; k < bins; ++k) {
    const double f = static_cast<double>(k) * bin_hz;
    if (f >= o.noise_band_lo_hz && f <= o.noise_band_hi_hz && shape[k] > 0.0)
      ratio.push_back(std::norm(spectrum_raw[k]) / shape[k]);
  }
  if (ratio.empty()) return smoothed;
  std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2),
                   ratio.end());
  // A bin of the mirrored series is a cosine transform: of noise, its power
  // is chi-square with one degree of freedom, whose median is 0.4549 of its
  // mean.
  const double level = ratio[ratio.size() / 2] / kChi2OneMedian;

  // Periodogram averaged over +-average_bins (a running sum).
  std::vector<double> power(bins), averaged(bins);
  for (std::size_t k = 0; k < bins; ++k) power[k] = std::norm(spectrum[k]);
  const auto w = static_cast<std::ptrdiff_t>(std::max(o.average_bins, 0));
  for (std::size_t k = 0; k < bins; ++k) {
    const auto lo = std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(k) - w);
    const auto hi = std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(bins) - 1,
                                             static_cast<std::ptrdiff_t>(k) + w);
    double sum = 0.0;
    for (std::ptrdiff_t j = lo; j <= hi; ++j) sum += power[static_cast<std::size_t>(j)];
    averaged[k] = sum / static_cast<double>(hi - lo + 1);
  }
  for (std::size_t k = 1; k < bins; ++k) {
    const double noise = level * shape[k] * smoother_gain2[k];
    const double gain = noise <= 0.0        ? 1.0
                        : averaged[k] > 0.0 ? std::clamp(1.0 - noise / averaged[k], 0.0, 1.0)
                                            : 0.0;
    spectrum[k] *= gain;
  }
  // The other half of the spectrum: the conjugates (a real series).
  spectrum.resize(m);
  for (std::size_t k = 1; k < m - bins + 1; ++k) spectrum[m - k] = std::conj(spectrum[k]);
  std::vector<double> y;
  fft.inv(y, spectrum);
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k)
    out[k] = std::isfinite(smoothed[k]) ? y[k] + mean : smoothed[k];
  return out;
}

}  // namespace metrack::estimator
