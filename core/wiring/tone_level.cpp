#include "core/wiring/tone_level.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "core/units.h"

namespace metrack::wiring {

double tone_amplitude(const float* x, int channels, int channel, std::int64_t frames,
                      double frequency_hz, double sample_rate_hz, int window) {
  if (frames <= 0 || channels <= 0 || channel < 0 || channel >= channels) return 0.0;
  const std::int64_t n_win = std::clamp<std::int64_t>(window, 1, frames);
  const std::int64_t hop = std::max<std::int64_t>(1, n_win / 4);
  // Hann weights and the rotating phasor of one window; the phase of each window's
  // start drops out of |X|, so every window reuses them.
  std::vector<std::complex<double>> kernel(static_cast<std::size_t>(n_win));
  double weight_sum = 0.0;
  const double w_step = kTwoPi / static_cast<double>(n_win);
  const double f_step = kTwoPi * frequency_hz / sample_rate_hz;
  for (std::int64_t n = 0; n < n_win; ++n) {
    const double w = n_win > 1 ? 0.5 - 0.5 * std::cos(w_step * (static_cast<double>(n) + 0.5))
                               : 1.0;
    weight_sum += w;
    kernel[static_cast<std::size_t>(n)] = std::polar(w, -f_step * static_cast<double>(n));
  }
  double best = 0.0;
  for (std::int64_t start = 0; start + n_win <= frames; start += hop) {
    std::complex<double> acc = 0.0;
    const float* p = x + start * channels + channel;
    for (std::int64_t n = 0; n < n_win; ++n)
      acc += kernel[static_cast<std::size_t>(n)] * static_cast<double>(p[n * channels]);
    best = std::max(best, 2.0 * std::abs(acc) / weight_sum);
  }
  return best;
}

double peak_abs(const float* x, int channels, int channel, std::int64_t frames) {
  double peak = 0.0;
  if (channels <= 0 || channel < 0 || channel >= channels) return 0.0;
  for (std::int64_t n = 0; n < frames; ++n)
    peak = std::max(peak, std::abs(static_cast<double>(x[n * channels + channel])));
  return peak;
}

double to_dbfs(double amplitude) {
  return amplitude > 0.0 ? 20.0 * std::log10(amplitude)
                         : -std::numeric_limits<double>::infinity();
}

}  // namespace metrack::wiring
