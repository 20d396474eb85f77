#pragma once
// Sensor characterization jobs (paper 2.2, DESIGN 3 and 6):
//  - simulate_characterization: the Helmholtz-coil noise sweep of one element
//    on the simulated bench -> DIR/characterization.wav (channel 0 = ME
//    element, 1 = reference magnetometer) and DIR/truth.json;
//  - run_characterize: a sweep recording (an audio file, or an HDF5 session
//    recorded with `record --helmholtz-output` on real hardware) -> the
//    element's equalizer parameters, sensitivity, carrier phases and fit
//    quality; optionally written into a rig (rig.json keeps its unknown keys)
//    once the fit passes the quality gates (core/characterization/quality.h),
//    keeping the previous rig as a backup.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/characterization/characterize.h"
#include "core/characterization/quality.h"
#include "io/jobs/job.h"

namespace metrack::io {

inline constexpr const char* kCharacterizationFormat = "metrack-characterization/1";

struct CharacterizationSimOptions {
  std::string element = "S0-X";  // a Table A1 element (sensor-axis), or explicit values below
  std::optional<double> center_frequency_hz, bandwidth_hz, gain_db, sensitivity_v_per_t;
  double duration_s = 30.0;
  std::uint64_t seed = 1;
  std::string out_dir;
  bool force = false;  // replace existing characterization.wav / truth.json
};

struct CharacterizationSimResult {
  std::string audio_path, truth_path;
  double reference_sensitivity_v_per_t = 0.0;
  bool cancelled = false;  // nothing written
};

CharacterizationSimResult simulate_characterization(const CharacterizationSimOptions& options,
                                                    const JobContext& job = {});

struct CharacterizeOptions {
  std::string audio_path;    // a sweep recording, or
  std::string session_path;  // an HDF5 session with raw samples
  int sensor_channel = 0;
  int reference_channel = 1;
  double reference_sensitivity_v_per_t = 0.0;
  // Volts per full-scale unit of each channel; default: the session rig's
  // input_full_scale_v, else 1.
  std::optional<double> sensor_full_scale_v, reference_full_scale_v;
  std::string out_path;  // JSON (optional)
  std::string rig_path;  // with element + update: write the result into the rig
  std::string element;   // "S0-X"
  bool update = false;
  // With update: write the updated rig here instead of in place (in place
  // keeps the old rig as RIG.bak-<UTC time>).
  std::string rig_out_path;
  // Replace an existing --out / --rig-out, and write into the rig although the
  // fit fails the quality gates.
  bool force = false;
};

struct CharacterizeReport {
  characterization::CharacterizationResult result;
  std::vector<double> carriers_hz;
  std::string element;
  std::string origin;                        // the recording characterized
  characterization::QualityVerdict quality;  // against the rig's element, if one was named
  std::string rig_written;                   // the rig file written (update), empty otherwise
  std::string rig_backup;                    // the previous rig kept (in-place update)
  // --update without --force, and the fit failed the quality gates: the rig
  // was not written (quality.problems says why).
  bool update_refused = false;
  bool cancelled = false;  // stopped while reading the sweep: nothing fitted or written
};

CharacterizeReport run_characterize(const CharacterizeOptions& options, const JobContext& job = {});

nlohmann::json characterization_to_json(const CharacterizeReport& report);
std::string format_characterization(const CharacterizeReport& report);

// "S0-X" -> (sensor index, element index) in the rig; throws naming the rig.
std::pair<int, int> find_element(const Rig& rig, const std::string& name,
                                 const std::string& rig_path);

}  // namespace metrack::io
