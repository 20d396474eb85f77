#pragma once
// ChannelHealth: the figures the studio's channel-health view shows, per
// sensor element and carrier, and per input channel:
//   - SNR of the carrier phasor in one estimate window, from a spectrum of the
//     element's raw channel (see snr below);
//   - quadrature (phase) residual: the RMS over the last second of the angle
//     between X_ij/I_j and its expected axis (DESIGN 2, step 3; the pipeline's
//     SignedField::phase_residual_rad), over valid frames only;
//   - clipping and non-finite samples: frames with any in the last 2 s.
//
// SNR at carrier f (element or shunt channel), in the matched filter's noise
// bandwidth B = fs / L (25 Hz for L = 1920, a rectangular window):
//   signal power P = sum of PSD x bin over |f' - f| <= kSignalHalfWidthHz,
//                    minus the noise in those bins;
//   noise density N0 = median PSD over bins within half a carrier spacing of f
//                    and at least kGuardHz from every carrier (the median
//                    ignores a mains harmonic between two carriers);
//   SNR = 10 log10(P / (N0 B)) dB.
//
// Lifecycle: construct(rig, input channels) -> push(FrameResult) per frame and
// update_snr(spectra) now and then (spectra from a SpectrumMonitor over
// monitored_channels()) -> read the figures. Single-threaded (the GUI's).
#include <cstdint>
#include <string>
#include <vector>

#include "core/pipeline.h"
#include "io/live/spectrum_monitor.h"

namespace metrack::io {

class ChannelHealth {
 public:
  static constexpr double kSignalHalfWidthHz = 8.0;  // Blackman-Harris main lobe (4 bins of 1.46 Hz) plus motion sidebands
  static constexpr double kGuardHz = 9.0;             // noise bins this far from any carrier

  ChannelHealth(const Rig& rig, int input_channels, double residual_window_s = 1.0,
                double clip_window_s = 2.0);

  void push(const FrameResult& result);
  // Reads the spectra of every monitored channel it finds in `spectra`.
  void update_snr(const SpectrumMonitor& spectra);
  void clear();

  // Element channels (sensor-major, x y z) then the shunt channels (rig coil order).
  std::vector<int> monitored_channels() const;

  int element_count() const { return static_cast<int>(element_channel_.size()); }
  int carrier_count() const { return static_cast<int>(carrier_hz_.size()); }
  int element_channel(int element) const { return element_channel_[static_cast<std::size_t>(element)]; }
  int shunt_channel(int coil) const { return shunt_channel_[static_cast<std::size_t>(coil)]; }
  double carrier_hz(int carrier) const { return carrier_hz_[static_cast<std::size_t>(carrier)]; }
  std::string element_name(int element) const;  // "S0.x"
  std::string coil_name(int coil) const;        // "A0.x"

  // NaN until a spectrum is known; -inf when the carrier is not above the noise.
  double snr_db(int element, int carrier) const;
  double shunt_snr_db(int coil) const;
  // Degrees; NaN when no valid frame in the window.
  double phase_residual_rms_deg(int element, int carrier) const;
  // The pair's |z|^2-weighted figure (PairResult.field.phase_residual_rms_rad), RMS over the window.
  double pair_phase_residual_rms_deg(int pair) const;
  int clipped_frames(int channel) const;
  int nonfinite_frames(int channel) const;
  int channel_count() const { return channels_; }

 private:
  double snr_at(const SpectrumMonitor& spectra, int index, double f_hz) const;

  Rig rig_;
  int channels_ = 0;
  std::vector<int> element_channel_, shunt_channel_;
  std::vector<double> carrier_hz_;
  std::vector<double> snr_db_, shunt_snr_db_;
  // Ring of the last residual_frames_ frames: [frame][element * K + carrier], NaN = invalid.
  int residual_frames_ = 1, clip_frames_ = 1;
  std::vector<double> residual_, pair_residual_;
  std::vector<std::uint8_t> clipped_, nonfinite_;  // [frame][channel]
  std::int64_t pushed_ = 0;
};

}  // namespace metrack::io
