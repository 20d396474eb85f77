#pragma once
// The calibration set, "metrack-calibration-set/1": what a spatial calibration
// was trained on and how, so that it can be audited or retrained (another
// method, another range) without the raw audio. Written by `metrack calibrate
// --set-out` and the studio's calibration wizard; read by `metrack calibrate
// --set`, h5py and MATLAB. The layout for other tools is
// docs/user/formats/calibration-set-format.md (the names below are the ones it lists;
// change both together).
//
// Contents: the calibration JSON exactly as written beside it, the rig, the
// pooled element phases per pair, and per recording its identity (file name,
// SHA-256, duration, subject/task), the reference's time offset and, per pair,
// every frame's field ratios z = X/I, validity and reference distance; then
// the before/after error table of training and validation, and each pair's
// cost curve.
//
// Written whole, once: the caller writes to io/output_file.h's temporary name
// and renames (a set is never seen half written). Not SWMR: nothing is
// appended later.
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/field.h"

namespace metrack::io {

inline constexpr const char* kCalibrationSetFormat = "metrack-calibration-set/1";
inline constexpr const char* kCalibrationSetFormatPrefix = "metrack-calibration-set/";

// One pair of one recording, every frame the engine produced.
struct CalibrationSetPair {
  std::string name;                                 // "A0-S1"
  Eigen::Matrix3d scale = Eigen::Matrix3d::Zero();  // pair_scale of the recording's rig
  Eigen::Matrix3d prior = Eigen::Matrix3d::Zero();  // pair_phase_prior, rad
  std::vector<double> time_s;                       // frame time (audio clock)
  std::vector<PairRatios> ratio;                    // z[3i + j]: element i, coil j
  std::vector<std::uint8_t> valid;                  // the engine's validity
  std::vector<double> reference_m;                  // NaN where none
};

struct CalibrationSetRecording {
  std::string role;                              // "training" or "validation"
  std::string label;                             // as the reports name it (the path given)
  std::string file_name, sha256;                 // the session or audio file
  std::string reference_file, reference_sha256;  // empty for a session's stored reference
  double duration_s = 0.0;
  std::string subject, task;  // a session's metadata; else empty
  // A reference sample stamped t was taken as ME time t + offset.
  double reference_offset_s = 0.0;
  std::string alignment = "none";                                 // stored | none | given | auto
  double correlation = std::numeric_limits<double>::quiet_NaN();  // auto only
  double next_best_correlation = std::numeric_limits<double>::quiet_NaN();
  std::vector<CalibrationSetPair> pairs;
};

// One row of the before/after table (paper Table 1, per pair and recording).
struct CalibrationSetResult {
  std::string role, recording, pair;
  std::int64_t count = 0;
  double mae_before_m = 0.0, mae_after_m = 0.0;
  double rmse_before_m = 0.0, rmse_after_m = 0.0;
  double bias_before_m = 0.0, bias_after_m = 0.0;
};

struct CalibrationSet {
  std::string calibration_json;  // byte for byte the calibration JSON
  std::string rig_json, rig_fingerprint;
  std::string method = "paper-gd";
  double max_distance_m = 0.6;
  int threads = 1;
  std::string operator_name, notes;
  std::string created_utc;                            // the writer fills in now if empty
  std::string software_version;                       // read only (the writer stores its own)
  std::map<std::string, Eigen::Matrix3d> phases_rad;  // pooled, every pair trained on
  std::vector<CalibrationSetRecording> recordings;
  std::vector<CalibrationSetResult> results;
  std::map<std::string, std::vector<double>> cost_curves_m2;  // per pair, per iteration
};

// Creates `path` (H5F_ACC_TRUNC: pass OutputFile::temp_path()) and writes
// the set. Throws metrack::Error naming the file (also for a recording whose
// pair series differ in length).
void write_calibration_set(const std::string& path, const CalibrationSet& set);

// Throws metrack::Error naming the file and the dataset or key at fault: not
// HDF5, another format or version, damaged, inconsistent lengths.
CalibrationSet read_calibration_set(const std::string& path);

// True when `path` is an HDF5 file whose format attribute names a calibration
// set (any version).
bool is_calibration_set(const std::string& path);

}  // namespace metrack::io
