#pragma once
// The "precise" estimator's smoothing (docs/dev/architecture.md#the-precise-estimator): a
// zero-phase low-pass of a pair's X/I ratios over frames, before the magnitude and the distance.
//
// Why there: the 40 ms matched filter passes ~25 Hz of noise bandwidth, while
// gait moves below ~8 Hz. Averaging the ratios (the field domain) before
// r ∝ |theta|^(-1/3) keeps the nonlinearity from turning noise into bias, as
// smoothing the distances would not.
//
// The filter: a symmetric FIR, a windowed sinc (Kaiser window) with 2h + 1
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
#include <string>
#include <vector>

#include "core/field.h"

namespace metrack::estimator {

// 2 * half_taps + 1 low-pass taps (windowed sinc, Kaiser window of
// kaiser_beta), normalized to a sum of 1: gain 1 at 0 Hz, half amplitude at
// the cutoff. Throws for a cutoff outside (0, frame_rate / 2), half_taps < 1
// or a negative beta.
std::vector<double> lowpass_taps(double cutoff_hz, double frame_rate_hz, int half_taps,
                                 double kaiser_beta);

// |H(f)| of symmetric taps (the tests' closed form check).
double taps_gain(const std::vector<double>& taps, double f_hz, double frame_rate_hz);

struct FieldSmootherOptions {
  // Gait moves below ~8 Hz. Measured on the simulator (docs/results/accuracy.md): 8 Hz gave
  // less error than 10 and 12 with noise, the same on ideal hardware at
  // 1 m/s, and the lowest Table 1 figures; 6 Hz starts to cut the motion.
  double cutoff_hz = 8.0;
  double frame_rate_hz = 93.75;  // 48 kHz / 512
  // 0.43 s either side with a Kaiser window of beta 6: within 0.06 % of
  // unit gain from 0 to 5 Hz (gait's harmonics), below -70 dB from 14 Hz. A
  // Hamming window of 28 taps either side rippled by 0.4 % at 2 Hz.
  int half_taps = 40;
  double kaiser_beta = 6.0;
};

// The estimators a run can use (`--estimator`): the paper's
// (docs/dev/architecture.md#signal-model), and "precise", the same ratios through the smoother
// below before the magnitude, the signed field and a calibration's weights.
enum class Estimator { kPaper, kPrecise };
const char* estimator_name(Estimator e);
// "paper" or "precise"; throws metrack::Error naming `what` and the value.
Estimator parse_estimator(const std::string& text, const std::string& what = "--estimator");
// The offline smoothing of "precise" at a rig's frame rate: 8 Hz, 0.43 s
// either side (zero phase: each frame's neighbours on both sides).
FieldSmootherOptions offline_smoothing(double frame_rate_hz);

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
  void emit_frame(std::int64_t centre, const Output& out);

  std::vector<double> taps_;
  int half_ = 0;
  std::vector<PairRatios> ring_;
  std::vector<std::uint8_t> valid_;
  std::int64_t pushed_ = 0;
};

// A whole series at once (offline): exactly what pushing every frame and
// finishing gives. valid[n] == 0 marks an n/a frame (stays n/a, ignored as a
// neighbour); z and valid have the same length.
std::vector<PairRatios> smooth_series(const std::vector<PairRatios>& z,
                                      const std::vector<std::uint8_t>& valid,
                                      const FieldSmootherOptions& options);

}  // namespace metrack::estimator
