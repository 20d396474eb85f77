#pragma once
// CoilMonitor: each coil's RMS current from its shunt phasor
// (FrameResult.coil_current_a is a peak phasor: RMS = |I| / sqrt(2)) against
// its nominal, with the alarm the studio shows.
//
// Nominal: the rig (rig.json) names each actuator's drive_rms_v but
// no coil impedance, so the nominal current cannot come from the rig. It is
// the median RMS of the first `learn_s` seconds of frames in which the coil
// carries current (>= min_current_a): a coil that is silent at start does
// not poison its nominal, and a later drift, open or short shows against it.
// States (debounced over `debounce_frames` frames, about 30 ms):
//   kSilent   RMS below min_current_a (1 mA, core's kMinCoilCurrentA): coil
//             open, amplifier off or cable off; the pipeline drops its pairs
//   kOffBand  |RMS / nominal - 1| > band_fraction (10 %)
//   kLearning the nominal is not known yet (and the coil carries current)
//   kOk
//
// Lifecycle: construct(rig) -> push() per frame (frames whose window is not
// full are ignored) -> reading(coil) -> reset() at a new session.
// Single-threaded (the GUI's).
#include <string>
#include <vector>

#include "core/pipeline.h"

namespace metrack::live {

// The first frames of a run that a coil monitor's users (the studio, `record`)
// do not push: an audio interface's carriers start only once its input has
// delivered, then fade in over 50 ms (docs/user/real-rig.md#the-first-samples-of-a-recording),
// so every coil reads silent for the first ~0.1-0.2 s of every run; that is
// no alarm. A coil still silent after this is one.
inline constexpr double kCoilStartupS = 0.5;

struct CoilMonitorOptions {
  double learn_s = 2.0;
  double band_fraction = 0.10;
  double min_current_a = kMinCoilCurrentA;
  int debounce_frames = 3;
};

enum class CoilState { kLearning, kOk, kOffBand, kSilent };
const char* to_string(CoilState s);

struct CoilReading {
  double rms_a = 0.0;
  double nominal_rms_a = 0.0;  // NaN while learning
  double deviation = 0.0;      // rms / nominal - 1 (NaN while learning)
  CoilState state = CoilState::kLearning;
  bool alarm() const { return state == CoilState::kOffBand || state == CoilState::kSilent; }
};

class CoilMonitor {
 public:
  explicit CoilMonitor(const Rig& rig, CoilMonitorOptions options = {});

  void push(const FrameResult& result);
  void reset();

  int coil_count() const { return static_cast<int>(readings_.size()); }
  const CoilReading& reading(int coil) const { return readings_[static_cast<std::size_t>(coil)]; }
  std::string coil_name(int coil) const;  // "A0.x"
  double carrier_hz(int coil) const;
  // One line for a log or a status text: "A0.y open or silent: 0.0 mA (< 1 mA)".
  std::string describe(int coil) const;
  const CoilMonitorOptions& options() const { return options_; }

 private:
  struct Coil {
    std::vector<double> learning;  // RMS values towards the nominal
    CoilState pending = CoilState::kLearning;
    int pending_frames = 0;
  };
  Rig rig_;
  CoilMonitorOptions options_;
  int learn_frames_ = 1;
  std::vector<CoilReading> readings_;
  std::vector<Coil> coils_;
};

}  // namespace metrack::live
