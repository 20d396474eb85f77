#pragma once
// Sensor characterization jobs (paper 2.2, docs/dev/architecture.md#characterization):
//  - simulate_characterization: the Helmholtz-coil noise sweep of one element
//    on the simulated bench -> DIR/characterization.wav (channel 0 = ME
//    element, 1 = reference magnetometer) and DIR/truth.json;
//  - run_characterize: a sweep recording (an audio file, or an HDF5 session
//    recorded with `record --helmholtz-output` on real hardware) -> the
//    element's equalizer parameters, sensitivity, carrier phases and fit
//    quality; optionally written into a rig (rig.json keeps its unknown keys)
//    once the fit passes the quality gates (core/characterization/quality.h),
//    keeping the previous rig as a backup; optionally written as a
//    characterization session (io/session_h5/characterization_session.h: the
//    two channels' raw samples, the setup, the spectra and the fit), which
//    `characterize --session` refits to the same numbers;
//  - write_elements_into_rig: fitted elements into a rig (the one path
//    run_characterize and the studio's workbench write a rig through).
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
  std::string audio_path;  // a sweep recording, or
  // an HDF5 session: an acquisition session with raw samples, or a
  // characterization session (recognized by its format attribute; refitted
  // from its raw samples with its stored setup)
  std::string session_path;
  int sensor_channel = 0;  // a characterization session: 0 = ME, 1 = reference
  int reference_channel = 1;
  // V/T; required, except for a characterization session (default: its setup's).
  std::optional<double> reference_sensitivity_v_per_t;
  // Volts per full-scale unit of each channel; default: a characterization
  // session's setup, the acquisition session rig's input_full_scale_v, else 1.
  std::optional<double> sensor_full_scale_v, reference_full_scale_v;
  std::string out_path;  // JSON (optional)
  std::string rig_path;  // with element + update: write the result into the rig
  // "S0-X"; default for a characterization session: its setup's element.
  std::string element;
  bool update = false;
  // With update: write the updated rig here instead of in place (in place
  // keeps the old rig as RIG.bak-<UTC time>).
  std::string rig_out_path;
  // Write a characterization session (.h5) of the analyzed channels (ME,
  // reference), the setup, the averaged spectra and the fit: complete or not
  // at all (a temporary name, renamed at the end); an existing file is never
  // replaced, --force or not (a session may be the only copy of a recording).
  std::string session_out_path;
  // Stored in --session-out's setup (default: a characterization session's own).
  std::optional<std::string> operator_name, notes;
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
  std::string session_written;               // --session-out, once complete
  // What --update records in the element (characterized_utc,
  // characterization_session): the sweep's start time for a characterization
  // session input, else the time of the run; the session holding the sweep
  // (absolute path; --session-out, else an input session), or empty.
  std::string characterized_utc;
  std::string characterization_session;
  // --update without --force, and the fit failed the quality gates: the rig
  // was not written (quality.problems says why).
  bool update_refused = false;
  bool cancelled = false;  // stopped while reading the sweep: nothing fitted or written
};

CharacterizeReport run_characterize(const CharacterizeOptions& options, const JobContext& job = {});

// One fitted element to write into a rig. The caller has checked the quality
// gates (characterization::assess_fit); this only writes.
struct ElementUpdate {
  std::string element;  // "S1-Y", a rig element
  // What is written: fc, fb, G (rounded to 0.001 Hz / dB), the peak
  // sensitivity (rounded to 1 V/T) and the carrier phases.
  dsp::SensorResponse response;
  double sensitivity_v_per_t = 0.0;
  std::vector<double> carrier_phase_rad;
  // The carriers the phases were measured at: must be the rig's coils' in rig
  // order (phases at other carriers would be written to the wrong coils).
  std::vector<double> carriers_hz;
  std::string characterized_utc;  // ISO 8601; "" = now
  // The session holding the sweep (written as given; "" = none: a
  // characterization_session key left by an earlier characterization is removed).
  std::string session_path;
  // The recording characterized: the rig write never replaces it.
  std::string origin;
};
// The pieces of a fit that write_elements_into_rig writes.
ElementUpdate element_update(const std::string& element, const characterization::SensorFit& fit);

struct RigUpdateReport {
  std::string rig_written;  // the file written
  std::string rig_backup;   // the previous rig kept (in place), "" otherwise
  std::vector<std::string> elements;
};

// Writes every update into the rig at rig_path: in place (out_path "";
// keeping the old rig as RIG.bak-<UTC>) or into out_path (an existing one
// only with force). Each element gets its parameters and the extra keys
// characterized_utc and characterization_session (docs/user/formats/formats.md); every
// other key of the rig is kept. The new rig must read back valid, else
// nothing is written. Throws metrack::Error (an unknown or repeated element,
// carriers that are not the rig's, an invalid result), the rig then unchanged.
// `out_name` names out_path in messages (the CLI's option; "the new rig" in the studio).
RigUpdateReport write_elements_into_rig(const std::string& rig_path,
                                        const std::vector<ElementUpdate>& updates,
                                        const std::string& out_path, bool force,
                                        const std::string& out_name = "--rig-out");

nlohmann::json characterization_to_json(const CharacterizeReport& report);

// An earlier characterization of an element, as a characterization session
// holds it (its fit_json): name and the element's fc, fb, G and S, to compare
// a new fit with. Throws metrack::Error naming the file when the session has
// no fit or its fit_json lacks a value.
struct EarlierCharacterization {
  std::string element;
  Element values;
  std::string session_path, start_utc;
};
EarlierCharacterization read_earlier_characterization(const std::string& session_path);
// Whether `characterize --session path` may omit --sensor-channel and
// --reference-channel: true for a characterization session (it names its
// channels), false for an acquisition session. A file that is neither, or a
// damaged characterization session, throws metrack::Error naming the file
// and what is wrong with it (never "--sensor-channel is required").
bool session_names_its_channels(const std::string& path);
std::string format_characterization(const CharacterizeReport& report);

// "S0-X" -> (sensor index, element index) in the rig; throws naming the rig.
std::pair<int, int> find_element(const Rig& rig, const std::string& name,
                                 const std::string& rig_path);

}  // namespace metrack::io
