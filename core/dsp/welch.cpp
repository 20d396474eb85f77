#include "core/dsp/welch.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/units.h"

namespace metrack::dsp {

std::vector<double> make_window(WindowKind kind, std::size_t n) {
  std::vector<double> w(n, 1.0);
  const double step = kTwoPi / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = step * static_cast<double>(i);
    switch (kind) {
      case WindowKind::kHann:
        w[i] = 0.5 - 0.5 * std::cos(x);
        break;
      case WindowKind::kBlackmanHarris:  // 4-term, -92 dB side lobes (Harris 1978)
        w[i] = 0.35875 - 0.48829 * std::cos(x) + 0.14128 * std::cos(2.0 * x) -
               0.01168 * std::cos(3.0 * x);
        break;
      case WindowKind::kRectangular:
        break;
    }
  }
  return w;
}

RealFft::RealFft(std::size_t n) : n_(n) {
  in_ = static_cast<double*>(fftw_malloc(sizeof(double) * n));
  out_ = reinterpret_cast<std::complex<double>*>(fftw_malloc(sizeof(fftw_complex) * (n / 2 + 1)));
  if (in_ == nullptr || out_ == nullptr) {
    fftw_free(in_);
    fftw_free(out_);
    throw Error("FFT: cannot allocate buffers for " + std::to_string(n) + " points");
  }
  // FFTW_ESTIMATE: planning by measurement would take seconds for the 192000
  // point segments and gains little for a transform run once per hop.
  plan_ = fftw_plan_dft_r2c_1d(static_cast<int>(n), in_, reinterpret_cast<fftw_complex*>(out_),
                               FFTW_ESTIMATE);
  if (plan_ == nullptr) {
    fftw_free(in_);
    fftw_free(out_);
    throw Error("FFT: no FFTW plan for " + std::to_string(n) + " points");
  }
}

RealFft::~RealFft() {
  fftw_destroy_plan(static_cast<fftw_plan>(plan_));
  fftw_free(in_);
  fftw_free(out_);
}

void RealFft::execute() {
  fftw_execute(static_cast<fftw_plan>(plan_));
}

Welch::Welch(const WelchConfig& config, int channels) : config_(config), channels_(channels) {
  if (channels != 1 && channels != 2) throw Error("Welch: channels must be 1 or 2");
  if (!(config.sample_rate_hz > 0.0)) throw Error("Welch: sample rate must be positive");
  if (!(config.overlap >= 0.0 && config.overlap < 1.0))
    throw Error("Welch: overlap " + std::to_string(config.overlap) + " must be in [0, 1)");
  const double n = std::round(config.segment_s * config.sample_rate_hz);
  if (!(n >= 16.0 && n <= 1 << 26))
    throw Error("Welch: segment of " + std::to_string(config.segment_s) +
                " s is not 16 samples to 2^26 samples long");
  n_ = static_cast<std::size_t>(n);
  hop_ = n_ - static_cast<std::size_t>(std::round(config.overlap * static_cast<double>(n_)));
  hop_ = std::max<std::size_t>(hop_, 1);
  window_ = make_window(config.window, n_);
  double sum_w2 = 0.0;
  for (const double w : window_) sum_w2 += w * w;
  density_scale_ = 1.0 / (config.sample_rate_hz * sum_w2);
  buf_y_.assign(n_, 0.0);
  if (channels_ == 2) buf_v_.assign(n_, 0.0);
  fft_ = std::make_unique<RealFft>(n_);
  sum_yy_.assign(bins(), 0.0);
  if (channels_ == 2) {
    spec_y_.assign(bins(), {});
    sum_vv_.assign(bins(), 0.0);
    sum_yv_.assign(bins(), {});
  }
}

Welch::~Welch() = default;

void Welch::reset() {
  fill_ = 0;
  segments_ = 0;
  std::fill(sum_yy_.begin(), sum_yy_.end(), 0.0);
  std::fill(sum_vv_.begin(), sum_vv_.end(), 0.0);
  std::fill(sum_yv_.begin(), sum_yv_.end(), std::complex<double>{});
}

double Welch::bin_hz() const {
  return config_.sample_rate_hz / static_cast<double>(n_);
}

std::vector<double> Welch::frequencies_hz() const {
  std::vector<double> f(bins());
  for (std::size_t k = 0; k < f.size(); ++k) f[k] = bin_hz() * static_cast<double>(k);
  return f;
}

void Welch::take(double y, double v) {
  buf_y_[fill_] = y;
  if (channels_ == 2) buf_v_[fill_] = v;
  if (++fill_ == n_) process_segment();
}

void Welch::push(std::span<const double> y) {
  if (channels_ != 1) throw Error("Welch: two-channel estimator needs both channels");
  for (const double s : y) take(s, 0.0);
}

void Welch::push(std::span<const double> y, std::span<const double> v) {
  if (channels_ != 2) throw Error("Welch: one-channel estimator given two channels");
  if (y.size() != v.size()) throw Error("Welch: channels of unequal length pushed");
  for (std::size_t i = 0; i < y.size(); ++i) take(y[i], v[i]);
}

void Welch::push_interleaved(const float* frames, std::size_t frame_count, int channel_count,
                             int y_channel, double y_scale, int v_channel, double v_scale) {
  if (y_channel < 0 || y_channel >= channel_count ||
      (channels_ == 2 && (v_channel < 0 || v_channel >= channel_count)))
    throw Error("Welch: channel index outside the " + std::to_string(channel_count) +
                " interleaved channels");
  const auto stride = static_cast<std::size_t>(channel_count);
  for (std::size_t i = 0; i < frame_count; ++i) {
    const float* f = frames + i * stride;
    take(y_scale * f[y_channel], channels_ == 2 ? v_scale * f[v_channel] : 0.0);
  }
}

void Welch::process_segment() {
  const std::size_t nb = bins();
  double* in = fft_->input();
  const std::complex<double>* out = fft_->output();
  for (std::size_t i = 0; i < n_; ++i) in[i] = window_[i] * buf_y_[i];
  fft_->execute();
  if (channels_ == 1) {
    for (std::size_t k = 0; k < nb; ++k) sum_yy_[k] += std::norm(out[k]);
  } else {
    std::copy(out, out + nb, spec_y_.begin());
    for (std::size_t i = 0; i < n_; ++i) in[i] = window_[i] * buf_v_[i];
    fft_->execute();
    for (std::size_t k = 0; k < nb; ++k) {
      sum_yy_[k] += std::norm(spec_y_[k]);
      sum_vv_[k] += std::norm(out[k]);
      sum_yv_[k] += spec_y_[k] * std::conj(out[k]);
    }
  }
  ++segments_;
  // Keep the overlapping tail as the start of the next segment.
  std::copy(buf_y_.begin() + static_cast<std::ptrdiff_t>(hop_), buf_y_.end(), buf_y_.begin());
  if (channels_ == 2)
    std::copy(buf_v_.begin() + static_cast<std::ptrdiff_t>(hop_), buf_v_.end(), buf_v_.begin());
  fill_ = n_ - hop_;
}

namespace {
// One-sided density: every bin but DC and (even n) Nyquist holds the power of
// its negative-frequency twin too.
double one_sided(std::size_t k, std::size_t n) {
  return (k == 0 || (n % 2 == 0 && k == n / 2)) ? 1.0 : 2.0;
}
}  // namespace

std::vector<double> Welch::psd() const {
  std::vector<double> p(bins(), 0.0);
  if (segments_ == 0) return p;
  const double s = density_scale_ / static_cast<double>(segments_);
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = one_sided(k, n_) * s * sum_yy_[k];
  return p;
}

std::vector<double> Welch::asd() const {
  std::vector<double> a = psd();
  for (double& x : a) x = std::sqrt(x);
  return a;
}

CrossSpectra Welch::spectra() const {
  if (channels_ != 2) throw Error("Welch: cross spectra need a two-channel estimator");
  CrossSpectra c;
  c.sample_rate_hz = config_.sample_rate_hz;
  c.bin_hz = bin_hz();
  c.segments = segments_;
  c.frequency_hz = frequencies_hz();
  const std::size_t nb = bins();
  c.psd_y.assign(nb, 0.0);
  c.psd_v.assign(nb, 0.0);
  c.csd_yv.assign(nb, {});
  if (segments_ == 0) return c;
  const double s = density_scale_ / static_cast<double>(segments_);
  for (std::size_t k = 0; k < nb; ++k) {
    const double g = one_sided(k, n_) * s;
    c.psd_y[k] = g * sum_yy_[k];
    c.psd_v[k] = g * sum_vv_[k];
    c.csd_yv[k] = g * sum_yv_[k];
  }
  return c;
}

TransferEstimate transfer_function(const CrossSpectra& spectra,
                                   double reference_sensitivity_v_per_t) {
  if (!(reference_sensitivity_v_per_t > 0.0) || !std::isfinite(reference_sensitivity_v_per_t))
    throw Error("characterization: reference sensitivity " +
                std::to_string(reference_sensitivity_v_per_t) + " V/T must be positive");
  const double s_ref = reference_sensitivity_v_per_t;
  TransferEstimate t;
  t.sample_rate_hz = spectra.sample_rate_hz;
  t.bin_hz = spectra.bin_hz;
  t.segments = spectra.segments;
  t.frequency_hz = spectra.frequency_hz;
  const std::size_t nb = spectra.frequency_hz.size();
  t.h_v_per_t.resize(nb);
  t.asd_ratio_v_per_t.resize(nb);
  t.coherence.resize(nb);
  t.asd_y_v_per_rthz.resize(nb);
  t.asd_v_t_per_rthz.resize(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const double syy = spectra.psd_y[k];
    const double svv = spectra.psd_v[k];  // V^2/Hz of the reference channel
    const std::complex<double> syv = spectra.csd_yv[k];
    const bool ok = svv > 0.0;
    // Reference in tesla: v_t = v / s_ref, so S_vv(T^2) = S_vv / s_ref^2 and
    // S_yv(V*T) = S_yv / s_ref; the ratios gain one factor s_ref.
    t.h_v_per_t[k] = ok ? syv / svv * s_ref : std::complex<double>{};
    t.asd_ratio_v_per_t[k] = ok ? std::sqrt(syy / svv) * s_ref : 0.0;
    t.coherence[k] = (ok && syy > 0.0) ? std::norm(syv) / (syy * svv) : 0.0;
    t.asd_y_v_per_rthz[k] = std::sqrt(syy);
    t.asd_v_t_per_rthz[k] = std::sqrt(svv) / s_ref;
  }
  return t;
}

}  // namespace metrack::dsp
