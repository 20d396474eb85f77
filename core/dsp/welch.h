#pragma once
// Welch's averaged, windowed periodogram (P. D. Welch, IEEE Trans. Audio
// Electroacoust. 15(2), 1967) for sensor characterization (paper 2.2, eq. 1;
// docs/dev/architecture.md#characterization): one-sided power / amplitude spectral densities of the
// ME channel y and the reference channel v, their cross-spectral density, and from these the
// sensor's complex transfer function H(f) = S_yv / S_vv in V/T, the paper's
// amplitude ratio A_yy / A_vv, and the magnitude-squared coherence.
//
// Streaming: samples are pushed in any block size; only one segment per channel
// is buffered and the running sums are kept per bin, so a recording of any
// length needs constant memory. Spectra come from FFTW (one r2c plan per
// object; FFTW planning is not thread-safe, so objects are made on one thread).
#include <complex>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

namespace metrack::dsp {

enum class WindowKind { kHann, kRectangular, kBlackmanHarris };

struct WelchConfig {
  double sample_rate_hz = 48000.0;
  double segment_s = 4.0;  // 4 s = 0.25 Hz bins at 48 kHz
  double overlap = 0.5;    // fraction of a segment shared with the next, in [0, 1)
  WindowKind window = WindowKind::kHann;
};

// Periodic window of length n (the DFT-even form, standard for spectral estimation).
std::vector<double> make_window(WindowKind kind, std::size_t n);

// RAII owner of an FFTW real-to-complex plan and its aligned buffers.
class RealFft {
 public:
  explicit RealFft(std::size_t n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  std::size_t size() const { return n_; }
  double* input() { return in_; }
  const std::complex<double>* output() const { return out_; }  // n/2 + 1 bins
  void execute();

 private:
  std::size_t n_;
  double* in_ = nullptr;
  std::complex<double>* out_ = nullptr;
  void* plan_ = nullptr;  // fftw_plan, opaque here so callers need not include fftw3.h
};

// One-sided spectral densities of two channels y and v averaged over segments.
// psd_* in unit^2/Hz, csd_yv = <Y conj(V)> in unit_y*unit_v/Hz (so H = S_yv/S_vv).
struct CrossSpectra {
  double sample_rate_hz = 0.0;
  double bin_hz = 0.0;
  std::size_t segments = 0;
  std::vector<double> frequency_hz;
  std::vector<double> psd_y, psd_v;
  std::vector<std::complex<double>> csd_yv;
};

class Welch {
 public:
  // channels: 1 (auto spectrum of y only) or 2 (y, v and their cross spectrum).
  // Throws metrack::Error for an unusable configuration.
  explicit Welch(const WelchConfig& config, int channels = 1);
  ~Welch();
  Welch(const Welch&) = delete;
  Welch& operator=(const Welch&) = delete;

  // One channel.
  void push(std::span<const double> y);
  // Two channels of equal length.
  void push(std::span<const double> y, std::span<const double> v);
  // Frames of an interleaved recording; each channel scaled (e.g. to volts).
  void push_interleaved(const float* frames, std::size_t frame_count, int channel_count,
                        int y_channel, double y_scale, int v_channel = -1, double v_scale = 1.0);

  // Forgets every sample and segment so far, keeping the window and the FFT
  // plan: one Welch serves estimate after estimate (live spectra, 3 a second).
  void reset();

  std::size_t segment_length() const { return n_; }
  std::size_t hop() const { return hop_; }
  std::size_t segments() const { return segments_; }
  std::size_t bins() const { return n_ / 2 + 1; }
  double bin_hz() const;
  std::vector<double> frequencies_hz() const;

  // Averages so far (zeros before the first full segment).
  std::vector<double> psd() const;  // of y, unit^2/Hz
  std::vector<double> asd() const;  // of y, unit/sqrt(Hz)
  CrossSpectra spectra() const;     // needs channels == 2

 private:
  void take(double y, double v);
  void process_segment();

  WelchConfig config_;
  int channels_;
  std::size_t n_, hop_;
  std::vector<double> window_;
  double density_scale_;  // 1 / (fs * sum w^2)
  std::vector<double> buf_y_, buf_v_;
  std::size_t fill_ = 0;
  std::size_t segments_ = 0;
  std::unique_ptr<RealFft> fft_;
  std::vector<std::complex<double>> spec_y_;
  std::vector<double> sum_yy_, sum_vv_;
  std::vector<std::complex<double>> sum_yv_;
};

// The sensor's transfer function from the ME channel y (volts) and the
// reference channel v (volts), the reference converted to tesla by its flat
// sensitivity (V/T).
struct TransferEstimate {
  double sample_rate_hz = 0.0;
  double bin_hz = 0.0;
  std::size_t segments = 0;
  std::vector<double> frequency_hz;
  std::vector<std::complex<double>> h_v_per_t;  // S_yv / S_vv (H1 estimator), V/T
  std::vector<double> asd_ratio_v_per_t;        // A_yy / A_vv (paper eq. 1), V/T
  std::vector<double> coherence;                // |S_yv|^2 / (S_yy S_vv), 0..1
  std::vector<double> asd_y_v_per_rthz;         // ME channel, V/sqrt(Hz)
  std::vector<double> asd_v_t_per_rthz;         // reference field, T/sqrt(Hz)
};

// Throws metrack::Error for a non-positive reference sensitivity.
TransferEstimate transfer_function(const CrossSpectra& spectra,
                                   double reference_sensitivity_v_per_t);

}  // namespace metrack::dsp
