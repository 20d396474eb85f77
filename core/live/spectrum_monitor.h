#pragma once
// SpectrumMonitor: live amplitude spectral densities of chosen input channels,
// computed from raw frames (the engine's raw tap) with core's Welch estimator
// (core/dsp/welch.h). Feeds the studio's spectra view and the
// channel-health SNR; the GUI only plots what comes out.
//
// Each compute() runs a fresh Welch estimate over the newest `average_s` of
// every channel (a sliding average: what a lab engineer expects of a live
// analyzer), so the averaging span can change at any time without a restart.
// Cost: segments x channels FFTs per compute(); call it a few times a second.
//
// Lifecycle: construct(config) -> set_channels() / set_average_s() at any time
// (a new channel set clears the history) -> push() raw frames as they come ->
// compute() when a new spectrum is wanted -> frequency_hz(), asd_v_per_rthz().
// Single-threaded (the GUI's): FFTW planning is not thread-safe.
#include <cstddef>
#include <memory>
#include <vector>

#include "core/dsp/welch.h"
#include "core/rig.h"

namespace metrack::live {

struct SpectrumConfig {
  double sample_rate_hz = 48000.0;
  // A sample of 1.0 is this many volts (docs/dev/architecture.md#input-scaling).
  double input_full_scale_v = 1.0;
  // 16384 samples = 2.93 Hz bins: carriers 50 Hz apart are well separated and
  // an element resonance (about 9 Hz wide) is resolved.
  std::size_t segment_length = 16384;
  // Blackman-Harris: -92 dB side lobes, so a strong carrier does not lift the
  // noise floor next to it (the SNR estimate reads that floor).
  dsp::WindowKind window = dsp::WindowKind::kBlackmanHarris;
  double overlap = 0.5;
  double band_lo_hz = 6000.0;  // the bins reported (paper 2.2: 6-9 kHz)
  double band_hi_hz = 9000.0;
  double average_s = 2.0;
  double max_average_s = 10.0;  // history kept per channel
};

// Config for a rig (its rate and full scale).
SpectrumConfig spectrum_config_for(const Rig& rig);

class SpectrumMonitor {
 public:
  // Throws metrack::Error for an unusable configuration (see Welch).
  explicit SpectrumMonitor(SpectrumConfig config);

  // Input channels to analyze (indices into the interleaved frames).
  void set_channels(std::vector<int> channels);
  // Clamped to [one segment, max_average_s].
  void set_average_s(double seconds);
  void clear();

  // Raw frames: frames x channels, interleaved, units of full scale.
  // Non-finite samples count as 0. Channels beyond the frame's count are skipped.
  void push(const float* interleaved, int frames, int channels);

  // Welch over the newest average_s (or what is buffered, at least one
  // segment). Returns false (and keeps the last spectra) before the first segment.
  bool compute();

  const std::vector<int>& channels() const { return channels_; }
  double average_s() const { return config_.average_s; }
  double buffered_s() const;
  double bin_hz() const;
  std::size_t segments() const { return segments_; }  // averaged in the last compute()
  // Bins within [band_lo_hz, band_hi_hz], and each channel's ASD there in V/sqrt(Hz).
  const std::vector<double>& frequency_hz() const { return frequency_hz_; }
  const std::vector<double>& asd_v_per_rthz(int index) const {
    return asd_[static_cast<std::size_t>(index)];
  }
  // PSD in V^2/Hz over the same bins (for figures that integrate power).
  const std::vector<double>& psd_v2_per_hz(int index) const {
    return psd_[static_cast<std::size_t>(index)];
  }
  // Index of channel `input_channel` in channels(), or -1.
  int index_of(int input_channel) const;
  const SpectrumConfig& config() const { return config_; }

 private:
  SpectrumConfig config_;
  std::vector<int> channels_;
  std::size_t capacity_ = 0;               // samples per channel ring
  std::vector<std::vector<double>> ring_;  // per channel, volts
  std::size_t write_ = 0, filled_ = 0;
  std::vector<double> frequency_hz_;
  std::vector<std::vector<double>> asd_, psd_;
  std::size_t first_bin_ = 0;
  std::size_t segments_ = 0;
  std::vector<double> scratch_;
  std::unique_ptr<dsp::Welch> welch_;  // reset for each channel in compute()
};

}  // namespace metrack::live
