#pragma once
// The "precise" estimator's smoothing (issue 13): a zero-phase low-pass of a
// pair's X/I ratios over frames, before the magnitude and the distance.
//
// Why there: the 40 ms matched filter passes ~25 Hz of noise bandwidth, while
// gait moves below ~10 Hz. Averaging the ratios (the field domain) before
// r ∝ |theta|^(-1/3) keeps the nonlinearity from turning noise into bias, as
// smoothing the distances would not.
//
// The filter: a symmetric FIR, a windowed sinc (Hamming window) with 2h + 1
// taps summing to 1: zero phase, at a delay of h frames. Streaming, bounded
// memory (2h + 1 frames per pair). Near n/a frames and at the ends of a
// recording the weights are renormalized over the valid neighbours; a frame
// that is itself n/a stays n/a.
//
// Lifecycle: construct (allocates) -> push() per frame, in order -> each push
// from the (h + 1)-th on yields the frame h back -> finish() yields the last h.
// Core: no I/O, no threads.
#include <complex>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/field.h"

namespace metrack::estimator {

// 2 * half_taps + 1 low-pass taps (windowed sinc, Hamming), normalized to a
// sum of 1: gain 1 at 0 Hz. Throws for a cutoff outside (0, frame_rate / 2)
// or half_taps < 1.
std::vector<double> lowpass_taps(double cutoff_hz, double frame_rate_hz, int half_taps);

// |H(f)| of symmetric taps (the tests' closed form check).
double taps_gain(const std::vector<double>& taps, double f_hz, double frame_rate_hz);

struct FieldSmootherOptions {
  double cutoff_hz = 10.0;       // gait moves below ~10 Hz
  double frame_rate_hz = 93.75;  // 48 kHz / 512
  int half_taps = 28;            // 0.3 s either side: the transition ~3 Hz wide
};

class FieldSmoother {
 public:
  using Output = std::function<void(std::int64_t frame, const PairRatios& smoothed, bool valid)>;

  explicit FieldSmoother(const FieldSmootherOptions& options = {});

  // One frame's ratios; `valid` false for an n/a frame (its ratio is ignored).
  // Calls `out` for frame (pushed - 1 - h) once it is known.
  void push(const PairRatios& ratio, bool valid, const Output& out);
  // The last h frames.
  void finish(const Output& out);

  int delay_frames() const { return half_; }
  const std::vector<double>& taps() const { return taps_; }

 private:
  void emit(std::int64_t centre, const Output& out);

  std::vector<double> taps_;
  int half_ = 0;
  std::vector<PairRatios> ring_;
  std::vector<std::uint8_t> valid_;
  std::int64_t pushed_ = 0;
};

}  // namespace metrack::estimator
