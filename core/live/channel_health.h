#pragma once
// ChannelHealth: the figures the studio's channel-health view shows, per
// sensor element and carrier, and per input channel:
//   - SNR of the carrier phasor in one estimate window, from a spectrum of the
//     element's raw channel (see snr below);
//   - quadrature (phase) residual: the |z|^2-weighted RMS over the last second
//     of the angle between z_ij = X_ij/I_j and its expected axis (the pipeline's
//     SignedField::phase_residual_rad), over valid
//     frames only (weighted, so that frames where the entry passes through a
//     field null, and its angle is noise, count little);
//   - clipping and non-finite samples: frames with any in the last 2 s;
//   - the noise floor of every element in field units (T/sqrt(Hz)).
//
// Verdicts (what the view colours) are judged against what the geometry
// allows: a healthy rig must look healthy (a first version showed
// red cells on the healthy default simulated rig). A low SNR at one carrier is geometry, not a
// fault: the element's axis lies across that coil's field there. So cells are never
// judged by their SNR; an element is judged over all carriers against the
// other elements of its node (which see the same field from other angles),
// and its noise floor against the other elements'. A phase residual is judged
// only beyond what its SNR explains (about 1/sqrt(2 SNR) rad).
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

#include "core/live/spectrum_monitor.h"
#include "core/pipeline.h"

namespace metrack::live {

enum class Verdict : std::uint8_t { kUnknown, kOk, kWarn, kBad };

struct ElementStatus {
  Verdict verdict = Verdict::kUnknown;
  std::string text;  // "ok", "no signal: 2 dB at best, S0.y 47 dB", "noise 24 dB above the others"
};

// The Welch spectrum the health figures read: 32768-point segments (1.46 Hz
// bins: noise bins between the carriers, clear of their lobes) over 2 s.
SpectrumConfig health_spectrum_config(const Rig& rig);

class ChannelHealth {
 public:
  // An element whose best carrier is this far below its node's best element
  // is weak; below kNoSignalDb at best while a sibling exceeds kSiblingStrongDb,
  // it sees nothing (disconnected, dead, or the wrong channel).
  static constexpr double kWeakBelowSiblingsDb = 25.0;
  static constexpr double kNoSignalDb = 10.0, kSiblingStrongDb = 30.0;
  // Noise floor (field units) above the median of all elements: the
  // resonances differ, so some spread is normal.
  static constexpr double kNoisyWarnDb = 15.0, kNoisyBadDb = 25.0;
  // Phase residual: judged where the SNR is at least this, and only beyond
  // kResidualNoiseFactor times what noise explains. A pair's |z|^2-weighted
  // figure: warn / bad beyond these degrees. A single entry: a fault only near
  // quadrature, because a carrier close to an element's resonance has a real
  // residual while limbs move (the motion sidebands see the resonator's steep
  // phase slope, which the magnitude-only equalizer does not undo): 15-25
  // degrees on a healthy simulated rig.
  static constexpr double kResidualMinSnrDb = 20.0;
  static constexpr double kResidualWarnDeg = 15.0, kResidualBadDeg = 30.0;
  static constexpr double kEntryResidualBadDeg = 45.0;
  static constexpr double kResidualNoiseFactor = 3.0;

  static constexpr double kSignalHalfWidthHz =
      8.0;  // Blackman-Harris main lobe (4 bins of 1.46 Hz) plus motion sidebands
  static constexpr double kGuardHz = 9.0;  // noise bins this far from any carrier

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
  int element_channel(int element) const {
    return element_channel_[static_cast<std::size_t>(element)];
  }
  int shunt_channel(int coil) const { return shunt_channel_[static_cast<std::size_t>(coil)]; }
  double carrier_hz(int carrier) const { return carrier_hz_[static_cast<std::size_t>(carrier)]; }
  std::string element_name(int element) const;  // "S0.x"
  std::string coil_name(int coil) const;        // "A0.x"

  // NaN until a spectrum is known; -inf when the carrier is not above the noise.
  double snr_db(int element, int carrier) const;
  double shunt_snr_db(int coil) const;
  // Degrees, |z|^2-weighted; NaN when no valid frame in the window.
  double phase_residual_rms_deg(int element, int carrier) const;
  // The element's noise floor near the carriers, T/sqrt(Hz) (NaN until known).
  double noise_t_per_rthz(int element) const;
  ElementStatus element_status(int element) const;
  Verdict phase_verdict(int element, int carrier) const;
  Verdict pair_phase_verdict(int pair) const;
  // The pair's |z|^2-weighted figure (PairResult.field.phase_residual_rms_rad), RMS over the
  // window.
  double pair_phase_residual_rms_deg(int pair) const;
  int clipped_frames(int channel) const;
  int nonfinite_frames(int channel) const;
  int channel_count() const { return channels_; }

 private:
  // SNR in dB; the noise density next to the carrier in *noise_v2_per_hz.
  double snr_at(const SpectrumMonitor& spectra, int index, double f_hz,
                double* noise_v2_per_hz) const;
  Verdict residual_verdict(double residual_deg, double snr_db, double warn_deg,
                           double bad_deg) const;

  Rig rig_;
  int channels_ = 0;
  std::vector<int> element_channel_, shunt_channel_;
  std::vector<double> carrier_hz_;
  std::vector<double> snr_db_, shunt_snr_db_;
  std::vector<double>
      noise_v2_per_hz_;  // [element * K + carrier], the noise density next to the carrier
  std::vector<double> sensitivity_v_per_t_;  // per element
  // Ring of the last residual_frames_ frames: [frame][element * K + carrier], NaN = invalid.
  int residual_frames_ = 1, clip_frames_ = 1;
  std::vector<double> residual_, weight_, pair_residual_;
  std::vector<std::uint8_t> clipped_, nonfinite_;  // [frame][channel]
  std::int64_t pushed_ = 0;
};

}  // namespace metrack::live
