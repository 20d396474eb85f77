#pragma once
// Calibration JSON (docs/user/formats/formats.md#calibration-json, "format":
// "metrack-calibration/1" or "/2"): per pair the 27 weights (weights[9k + 3r + c] = row r, column c of
// W_k), the element phases phi it was trained with (phase_deg[i][j]: element i, coil j), and the
// training MAE before and after. Version 2 adds, per pair that has one, the orientation
// calibration "pose_map" (core/calibration/pose_calibration.h: "left" and "right", 3 rows of 3
// numbers each); a file is written as version 2 only when a pair has a pose map, so files
// without one stay readable by earlier versions. Both versions are read. Extra keys
// (iterations, stop reason, sample counts) are informative; readers ignore unknown keys.
#include <map>
#include <string>
#include <vector>

#include "core/pipeline.h"
#include "core/rig.h"
#include "core/rig_identity.h"

namespace metrack::io {

inline constexpr const char* kCalibrationFormat = "metrack-calibration/1";
inline constexpr const char* kCalibrationFormatPoseMap = "metrack-calibration/2";

struct PairCalibrationRecord {
  PairCalibration calibration;
  double train_mae_before_m = 0.0, train_mae_after_m = 0.0;
  std::size_t train_samples = 0;
  int iterations = 0;
  std::string stop_reason;
  // The pose map's training (informative): samples, relative field error before and after.
  std::size_t pose_train_samples = 0;
  double pose_rms_before = 0.0, pose_rms_after = 0.0;
};

struct CalibrationFile {
  std::string method = "paper-gd";
  // The estimator its field ratios came from ("paper" or "precise",
  // core/estimator/field_smoother.h): it is applied with the same one. Files
  // without the key (before metrack 0.3) were trained with "paper".
  std::string estimator = "paper";
  double max_distance_m = 0.6;
  std::vector<std::string> training;
  // rig_fingerprint() of the rig it was trained on; empty in files written
  // before metrack 0.2 (then no check is possible).
  std::string rig_fingerprint;
  // rig_hardware_fields() of that rig (core/rig.h), so that a mismatch can name
  // what differs; empty in files written before metrack 0.5.
  std::vector<RigHardwareField> rig_hardware;
  std::map<std::string, PairCalibrationRecord> pairs;
};

// Strict: a missing required key, a known key of the wrong type, an empty
// file or a calibration of no pair is an error naming the file and the key.
CalibrationFile read_calibration_file(const std::string& path);
// The file's text, as read_calibration_file reads it (to store it verbatim).
std::string read_calibration_text(const std::string& path);
// The same from the file's text (e.g. a session's /calibration_json); origin
// names it in errors.
CalibrationFile parse_calibration(const std::string& text, const std::string& origin);
std::string calibration_text(const CalibrationFile& file);
// Through io/output_file.h (never an input, never over a file unless forced).
void write_calibration_file(const std::string& path, const CalibrationFile& file,
                            const std::vector<std::string>& inputs = {}, bool force = false);

// Per pair of the rig (actuator-major) the calibration to apply, or none.
// Throws when the file names a pair the rig does not have; rig pairs the file
// lacks come back empty and are listed in `uncalibrated`.
std::vector<std::optional<PairCalibration>> calibration_for_rig(
    const CalibrationFile& file, const std::string& file_path, const Rig& rig,
    const std::string& rig_path, std::vector<std::string>* uncalibrated = nullptr);

// What to tell a user when `file` was trained on a rig other than `rig` (the
// fingerprints differ, core/rig.h rig_fingerprint_matches); empty when they match
// or the file has none. Names the hardware fields that differ where the file
// records them ("element S1.y input_channel: 7 in the calibration, 8 here").
std::string rig_mismatch(const CalibrationFile& file, const std::string& file_origin,
                         const Rig& rig, const std::string& rig_origin);

// The calibration a run applies: the file at `path` if one is given, else
// `stored_text` (a session's /calibration_json, named `stored_origin` in
// messages), else none. A file that is given must be a valid calibration:
// empty, unreadable or partly valid is an error, never "no calibration".
struct ResolvedCalibration {
  std::string text;    // the JSON in effect, stored with a recording; empty = none
  std::string origin;  // where it came from (file or session dataset)
  std::vector<std::optional<PairCalibration>> pairs;  // per pair of the rig
  std::vector<std::string> warnings;                  // rig pairs without weights, no fingerprint
  std::string rig_mismatch;         // non-empty: trained on another rig (warn or ask)
  std::string estimator = "paper";  // the estimator it was trained with
  bool applied() const { return !text.empty(); }
};
ResolvedCalibration resolve_calibration(const std::string& path, const std::string& stored_text,
                                        const std::string& stored_origin, const Rig& rig,
                                        const std::string& rig_origin);

}  // namespace metrack::io
