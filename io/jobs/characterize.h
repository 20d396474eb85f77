#pragma once
// Sensor characterization jobs (paper 2.2, DESIGN 3 and 6):
//  - simulate_characterization: the Helmholtz-coil noise sweep of one element
//    on the simulated bench -> DIR/characterization.wav (channel 0 = ME
//    element, 1 = reference magnetometer) and DIR/truth.json;
//  - run_characterize: a sweep recording -> the element's equalizer
//    parameters, sensitivity, carrier phases and fit quality; optionally
//    written into a rig (rig.json keeps its unknown keys).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/characterization/characterize.h"
#include "io/jobs/progress.h"

namespace metrack::io {

inline constexpr const char* kCharacterizationFormat = "metrack-characterization/1";

struct CharacterizationSimOptions {
  std::string element = "S0-X";  // a Table A1 element (sensor-axis), or explicit values below
  std::optional<double> center_frequency_hz, bandwidth_hz, gain_db, sensitivity_v_per_t;
  double duration_s = 30.0;
  std::uint64_t seed = 1;
  std::string out_dir;
};

struct CharacterizationSimResult {
  std::string audio_path, truth_path;
  double reference_sensitivity_v_per_t = 0.0;
};

CharacterizationSimResult simulate_characterization(const CharacterizationSimOptions& options,
                                                    const Progress& progress = {});

struct CharacterizeOptions {
  std::string audio_path;
  int sensor_channel = 0;
  int reference_channel = 1;
  double reference_sensitivity_v_per_t = 0.0;
  double sensor_full_scale_v = 1.0;
  double reference_full_scale_v = 1.0;
  std::string out_path;     // JSON (optional)
  std::string rig_path;     // with element + update: write the result into the rig
  std::string element;      // "S0-X"
  bool update = false;
};

struct CharacterizeReport {
  characterization::CharacterizationResult result;
  std::vector<double> carriers_hz;
  std::string element;
};

CharacterizeReport run_characterize(const CharacterizeOptions& options, const Progress& progress = {});

nlohmann::json characterization_to_json(const CharacterizeReport& report);
std::string format_characterization(const CharacterizeReport& report);

// "S0-X" -> (sensor index, element index) in the rig; throws naming the rig.
std::pair<int, int> find_element(const Rig& rig, const std::string& name, const std::string& rig_path);

}  // namespace metrack::io
