#pragma once
// The wiring check's verdicts (docs/dev/decisions/0034-the-wiring-check.md): one tone was played
// on each coil's output in turn, after a recording with nothing playing (the noise floor); from
// what every input recorded, say per output where it was heard, per input what it heard, and
// whether that is what the rig file says. Pure functions of the recordings: the device and the
// playing are io/jobs/check_wiring.h's.
//
// What the rig says: a coil's output comes back on its shunt input (current_channel), louder
// there than on any other input that is not a sensor element; a sensor element hears some coil
// (through the field, at a level that depends on where it is); inputs the rig does not use are
// expected to hear nothing. Which sensor element is which axis cannot be told from levels alone
// (that needs a known pose): a sensor element is checked for being alive, not for its place.
#include <cstdint>
#include <string>
#include <vector>

#include "core/rig.h"

namespace metrack::wiring {

struct Thresholds {
  // Heard: the tone's level at least this far above the input's noise floor at that frequency
  // (measured with nothing playing, by the same loudest-window rule) ...
  double heard_above_floor_db = 20.0;
  // ... and above this absolute level (an input of digital zeros has a floor of -infinity).
  double heard_min_dbfs = -120.0;
  // Another input that is not a sensor element hearing a coil within this many dB of the coil's
  // own shunt: the current monitor could no longer tell the two apart.
  double crosstalk_limit_db = -20.0;
  // The analysis window (tone_level.h); 0.1 s resolves 10 Hz, a fifth of the default rig's
  // 50 Hz carrier spacing.
  double window_s = 0.1;
  // False: a sensor element that hears no coil is reported, not counted as a disagreement
  // (the coils checked before the sensors are mounted).
  bool judge_sensors = true;
};

enum class InputRole { kShunt, kSensor, kUnused };

// One played output: the coil on it, its carrier and the shunt input the rig gives it.
struct ProbedOutput {
  int output = 0;
  int coil = 0;           // global coil index (rig order)
  std::string coil_name;  // "A0.x"
  double frequency_hz = 0.0;
  int shunt_input = 0;
};

struct RigInput {
  int input = 0;
  InputRole role = InputRole::kUnused;
  int coil = -1;     // kShunt: whose shunt
  std::string name;  // kShunt: the coil ("A0.x"); kSensor: the element ("S1.x"); kUnused: empty
  // "shunt of A0.x", "S1.x", "not in the rig"
  std::string label() const;
};

struct WiringPlan {
  double sample_rate_hz = 48000.0;
  std::vector<ProbedOutput> outputs;  // in play order (rig order of the coils)
  std::vector<RigInput> inputs;       // one per input channel of the device, index = channel
};

// The plan for `rig` on a device with `input_channels` inputs. Throws metrack::Error naming
// the rig's first input that the device lacks.
WiringPlan wiring_plan(const Rig& rig, int input_channels);

// frames x channels interleaved samples in full-scale units.
struct Capture {
  int channels = 0;
  std::int64_t frames = 0;
  std::vector<float> samples;
};

enum class OutputVerdict {
  kAsTheRigSays,   // loudest (of the inputs that are not sensor elements) on its shunt input
  kHeardElsewhere, // louder on another input than on its shunt, or not on its shunt at all
  kHeardNowhere,
};
const char* to_string(OutputVerdict v);

struct OutputResult {
  ProbedOutput probe;
  std::vector<double> level_dbfs;  // per input, at probe.frequency_hz
  std::vector<double> floor_dbfs;  // per input, the same with nothing playing
  std::vector<int> heard;          // inputs that heard it, loudest first
  // The loudest input that heard it and is not a sensor element; -1 if none.
  int loudest_wired_input = -1;
  OutputVerdict verdict = OutputVerdict::kHeardNowhere;
  // Inputs other than its shunt and the sensor elements within crosstalk_limit_db of the shunt.
  std::vector<int> strong_crosstalk;
  bool agrees() const {
    return verdict == OutputVerdict::kAsTheRigSays && strong_crosstalk.empty();
  }
};

enum class InputVerdict {
  kOk,           // a shunt that hears its coil loudest, a sensor element that hears a coil,
                 // an unused input that hears nothing
  kDigitalZero,  // every sample of every recording exactly 0
  kNoiseOnly,    // signal, but no played tone heard
  kWrongOutput,  // a shunt whose loudest tone is another coil's
  kUnusedHears,  // an input the rig does not use hears a coil (a note, not a disagreement)
};
const char* to_string(InputVerdict v);

struct InputResult {
  RigInput input;
  InputVerdict verdict = InputVerdict::kOk;
  std::vector<int> heard;  // indices into WiringReport::outputs, loudest first
  double peak_abs = 0.0;   // over every recording
  double floor_min_dbfs = 0.0, floor_max_dbfs = 0.0;  // over the probed frequencies
  bool judged = true;  // false: a sensor element under Thresholds::judge_sensors = false
  bool agrees() const {
    return !judged || verdict == InputVerdict::kOk || verdict == InputVerdict::kUnusedHears;
  }
};

// Two coils each heard on the other's shunt: a swapped pair of output or shunt cables (or of
// channels in the rig file).
struct Swap {
  int output_a = 0, output_b = 0;  // indices into WiringReport::outputs
};

struct WiringReport {
  Thresholds thresholds;
  std::vector<OutputResult> outputs;
  std::vector<InputResult> inputs;
  std::vector<Swap> swaps;
  bool agrees() const;
  // The report in plain words, one finding a line: the outputs, then the inputs that disagree
  // or hear something unexpected, the swaps, and a last line with the overall verdict.
  std::vector<std::string> lines() const;
  // One line: "coil A0.x (output 0, 7425 Hz): heard on input 12 (its shunt, as the rig says)..."
  std::string output_line(std::size_t k) const;
  std::string input_line(std::size_t i) const;
  std::string swap_line(const Swap& s) const;
};

// silence: the recording with nothing playing; tones[k]: the one made while plan.outputs[k]
// played. Every capture must have plan.inputs.size() channels. Throws metrack::Error if not.
WiringReport analyse_wiring(const WiringPlan& plan, const Capture& silence,
                            const std::vector<Capture>& tones, const Thresholds& thresholds = {});

}  // namespace metrack::wiring
