#pragma once
// The rig: actuators with their coils, sensor nodes with their elements, and the
// acquisition constants. Plain value types whose field names mirror rig.json
// (docs/user/formats/formats.md); validation is core (validate_rig), parsing is io (rig_json).
#include <optional>
#include <string>
#include <vector>

namespace metrack {

struct Coil {
  char axis = 'x';  // 'x', 'y' or 'z' of the actuator frame
  double frequency_hz = 0.0;
  int output_channel = 0;
  int current_channel = 0;            // input channel carrying the shunt voltage
  double moment_per_ampere_m2 = 0.0;  // K = N*A
};

struct Actuator {
  std::string name;
  std::string placement;
  double drive_rms_v = 0.0;
  std::vector<Coil> coils;  // exactly three: x, y, z
};

struct Element {
  char axis = 'x';
  int input_channel = 0;
  double center_frequency_hz = 0.0;
  double bandwidth_hz = 0.0;  // -3 dB width
  double gain_db = 0.0;       // level far from resonance relative to the peak (< 0)
  double sensitivity_v_per_t = 0.0;
  // Residual phase at each coil's carrier after the equalizer, one value per
  // coil of the rig in rig order (docs/dev/architecture.md#element-phases). io converts from
  // degrees.
  std::optional<std::vector<double>> carrier_phase_rad;
};

struct SensorNode {
  std::string name;
  std::string placement;
  std::string kind;               // "cube", "L", ...
  std::vector<Element> elements;  // exactly three: x, y, z
};

struct Rig {
  // Which physical rig this is (a serial number, "lab 2 treadmill rig"):
  // optional, but it makes two rigs with the same nominal parameters
  // distinguishable for rig_fingerprint().
  std::string rig_id;
  double sample_rate_hz = 48000.0;
  int frame_size = 512;
  int matched_filter_length = 1920;
  double input_full_scale_v = 1.0;
  double output_full_scale_v = 1.0;
  double shunt_ohm = 0.1;
  std::vector<Actuator> actuators;
  std::vector<SensorNode> sensors;
  // The JSON document this rig was read from, opaque to core: io writes it
  // back with the known keys replaced, so unknown keys survive.
  std::string source_json;

  int coil_count() const;
  // Highest input channel index used + 1: the recording must have at least this many.
  int required_input_channels() const;
  int required_output_channels() const;
  // Global coil index (rig order, actuator-major) of coil j of actuator a.
  int coil_index(int actuator, int coil) const { return 3 * actuator + coil; }
  // "A0-S1"
  std::string pair_name(int actuator, int sensor) const;
  int pair_count() const { return static_cast<int>(actuators.size() * sensors.size()); }
};

// Bounds validate_rig enforces that are not physical quantities (those come
// from core/plausible_range.h, the one table of plausible ranges): a value past
// them is a typo that would size buffers of gigabytes.
inline constexpr int kMaxMatchedFilterLength = 1 << 20;
inline constexpr int kMaxChannels = 1024;

// A short, stable identity of the physical rig a calibration was trained on: a
// hash of rig_hardware_fields() (core/rig_identity.h: the acquisition constants,
// every coil's carrier, channels and constant, every element's channel, fc, fb,
// G and S, the rig_id; not placements, kinds, drive levels or carrier phases) in
// canonical text, "fnv1a64:0123456789abcdef". Re-characterized sensors change it.
std::string rig_fingerprint(const Rig& rig);

// Checks every impossible value; throws metrack::Error naming the key path
// (e.g. "sensors[1].elements[2].input_channel: channel 3 already used by
// actuators[0].coils[0].current_channel"). Every physical quantity must lie in
// its row of core/plausible_range.h (carrier phases converted to degrees). Returns warnings that do
// not stop processing (a carrier that is not a whole number of cycles in the window).
std::vector<std::string> validate_rig(const Rig& rig);

}  // namespace metrack
