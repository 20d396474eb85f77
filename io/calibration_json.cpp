#include "io/calibration_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/plausible_range.h"
#include "core/units.h"
#include "io/distances_tsv.h"
#include "io/input_file.h"
#include "io/json_reader.h"
#include "io/output_file.h"
#include "io/version.h"

namespace metrack::io {

using nlohmann::json;

std::string read_calibration_text(const std::string& path) {
  return read_text_input(path, "calibration");
}

CalibrationFile read_calibration_file(const std::string& path) {
  return parse_calibration(read_calibration_text(path), path);
}

namespace {

// A coil's 3x3 block W_k must not erase that coil's field: the distance is
// (sum_k ||W_k theta_k||^2)^(-1/6), so blocks of zeros or of 1e-300 send the
// pair to n/a or to infinity, and a block that shrinks every direction 1000x
// makes every distance 10x too long. Refused: a largest singular value below
// kMinBlockGain. A singular block (rank 1 or 2) is allowed: the directions it
// keeps, and the other coils, still give a finite distance.
constexpr double kMinBlockGain = 1e-3;

void check_weight_blocks(const PairWeights& w, const JsonReader& r, const std::string& key) {
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3d m;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col)
        m(row, col) = w[static_cast<std::size_t>(9 * k + 3 * row + col)];
    const double largest = Eigen::JacobiSVD<Eigen::Matrix3d>(m).singularValues()(0);
    if (!(largest >= kMinBlockGain)) {
      char what[200];
      std::snprintf(what, sizeof what,
                    "coil %d's block (weights[%d..%d]) has a largest singular value of %g, below "
                    "%g: it erases the coil's field, it is not a calibration",
                    k, 9 * k, 9 * k + 8, largest, kMinBlockGain);
      r.fail(key + ".weights", what);
    }
  }
}

Eigen::Matrix3d read_matrix(const json& parent, const JsonReader& r, const std::string& origin,
                            const std::string& key, const char* name) {
  const json& m = r.array(parent, key, name);
  const std::string mkey = key + "." + name;
  if (m.size() != 3) r.fail(mkey, "expected 3 rows of 3 numbers");
  Eigen::Matrix3d out;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string row_key = JsonReader::index(mkey, i);
    if (!m[i].is_array() || m[i].size() != 3) r.fail(row_key, "expected 3 numbers");
    for (std::size_t j = 0; j < 3; ++j)
      out(static_cast<int>(i), static_cast<int>(j)) =
          check_range(range::kCalibrationWeight, r.number_at(m[i], row_key, j),
                      origin + ": " + JsonReader::index(row_key, j));
  }
  // The map must keep every direction of the field: a singular side erases part of it.
  const auto sv = Eigen::JacobiSVD<Eigen::Matrix3d>(out).singularValues();
  if (!(sv(2) >= kMinBlockGain * sv(0)) || !(sv(0) >= kMinBlockGain)) {
    char what[160];
    std::snprintf(what, sizeof what,
                  "singular values %g .. %g: it erases part of the field, it is not a calibration",
                  sv(2), sv(0));
    r.fail(mkey, what);
  }
  return out;
}

void read_pose_map(const json& m, const JsonReader& r, const std::string& origin, const std::string& key,
                   PairCalibrationRecord& rec) {
  calibration::PoseMap map;
  map.left = read_matrix(m, r, origin, key, "left");
  map.right = read_matrix(m, r, origin, key, "right");
  rec.calibration.pose_map = map;
  const int samples = r.integer_or(m, key, "train_samples", 0);
  if (samples < 0) r.fail(key + ".train_samples", "must not be negative");
  rec.pose_train_samples = static_cast<std::size_t>(samples);
  if (r.has(m, key, "relative_rms")) {
    const json& rms = r.object(m, key, "relative_rms");
    rec.pose_rms_before = r.number_or(rms, key + ".relative_rms", "before", 0.0);
    rec.pose_rms_after = r.number_or(rms, key + ".relative_rms", "after", 0.0);
  }
}

json matrix_json(const Eigen::Matrix3d& m) {
  json out = json::array();
  for (int i = 0; i < 3; ++i) out.push_back({m(i, 0), m(i, 1), m(i, 2)});
  return out;
}

}  // namespace

CalibrationFile parse_calibration(const std::string& text, const std::string& origin) {
  const json doc = parse_json_text(text, origin);
  const JsonReader r(origin);
  if (!doc.is_object()) r.fail("", "expected a JSON object (a metrack-calibration file)");
  const std::string format = r.text(doc, "", "format");
  if (format != kCalibrationFormat && format != kCalibrationFormatPoseMap)
    r.fail("format", "\"" + format + "\", expected \"" + kCalibrationFormat + "\" or \"" +
                         kCalibrationFormatPoseMap + "\"");
  CalibrationFile f;
  if (r.has(doc, "", "method")) f.method = r.text(doc, "", "method");
  if (r.has(doc, "", "estimator")) f.estimator = r.text(doc, "", "estimator");
  if (f.estimator != "paper" && f.estimator != "precise")
    r.fail("estimator", "\"" + f.estimator + "\", expected \"paper\" or \"precise\"");
  f.max_distance_m = r.number_or(doc, "", "max_distance_m", f.max_distance_m);
  if (!(f.max_distance_m > 0.0)) r.fail("max_distance_m", "must be a positive number of metres");
  check_range(range::kDistanceM, f.max_distance_m, origin + ": max_distance_m");
  if (r.has(doc, "", "training")) {
    const json& t = r.array(doc, "", "training");
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (!t[i].is_string()) r.fail(JsonReader::index("training", i), "expected a string");
      f.training.push_back(t[i].get<std::string>());
    }
  }
  f.rig_fingerprint = r.text_or(doc, "", "rig_fingerprint");
  if (r.has(doc, "", "rig_hardware")) {
    const json& hw = r.object(doc, "", "rig_hardware");
    for (const auto& [name, value] : hw.items()) {
      if (!value.is_string()) r.fail("rig_hardware." + name, "expected a string");
      f.rig_hardware.push_back({name, value.get<std::string>()});
    }
  }
  const json& pairs = r.object(doc, "", "pairs");
  if (pairs.empty()) r.fail("pairs", "empty: the file calibrates no pair");
  for (const auto& [name, p] : pairs.items()) {
    const std::string key = "pairs." + name;
    if (!p.is_object()) r.fail(key, "expected an object");
    PairCalibrationRecord rec;
    const json& w = r.array(p, key, "weights");
    if (w.size() != rec.calibration.weights.size())
      r.fail(key + ".weights", std::to_string(w.size()) + " values, expected 27 numbers");
    for (std::size_t k = 0; k < w.size(); ++k)
      rec.calibration.weights[k] =
          check_range(range::kCalibrationWeight, r.number_at(w, key + ".weights", k),
                      origin + ": " + JsonReader::index(key + ".weights", k));
    check_weight_blocks(rec.calibration.weights, r, key);
    const json& ph = r.array(p, key, "phase_deg");
    if (ph.size() != 3) r.fail(key + ".phase_deg", "expected 3 rows of 3 numbers");
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string row_key = JsonReader::index(key + ".phase_deg", i);
      if (!ph[i].is_array() || ph[i].size() != 3) r.fail(row_key, "expected 3 numbers");
      for (std::size_t j = 0; j < 3; ++j)
        rec.calibration.phase_rad(static_cast<int>(i), static_cast<int>(j)) =
            deg_to_rad(check_range(range::kPhaseDeg, r.number_at(ph[i], row_key, j),
                                   origin + ": " + JsonReader::index(row_key, j)));
    }
    if (r.has(p, key, "train_mae_m")) {
      const json& mae = r.object(p, key, "train_mae_m");
      rec.train_mae_before_m = r.number_or(mae, key + ".train_mae_m", "before", 0.0);
      rec.train_mae_after_m = r.number_or(mae, key + ".train_mae_m", "after", 0.0);
    }
    const int samples = r.integer_or(p, key, "train_samples", 0);
    if (samples < 0) r.fail(key + ".train_samples", "must not be negative");
    rec.train_samples = static_cast<std::size_t>(samples);
    rec.iterations = r.integer_or(p, key, "iterations", 0);
    rec.stop_reason = r.text_or(p, key, "stop_reason");
    if (r.has(p, key, "pose_map")) read_pose_map(r.object(p, key, "pose_map"), r, origin, key + ".pose_map", rec);
    f.pairs[name] = rec;
  }
  return f;
}

std::string calibration_text(const CalibrationFile& f) {
  json pairs = json::object();
  bool pose_maps = false;
  for (const auto& [name, r] : f.pairs) {
    json w = json::array(), ph = json::array();
    for (double v : r.calibration.weights) w.push_back(v);
    for (int i = 0; i < 3; ++i) {
      json row = json::array();
      for (int j = 0; j < 3; ++j) row.push_back(rad_to_deg(r.calibration.phase_rad(i, j)));
      ph.push_back(row);
    }
    pairs[name] = {
        {"weights", w},
        {"phase_deg", ph},
        {"train_mae_m", {{"before", r.train_mae_before_m}, {"after", r.train_mae_after_m}}},
        {"train_samples", r.train_samples},
        {"iterations", r.iterations},
        {"stop_reason", r.stop_reason}};
    if (r.calibration.pose_map) {
      pose_maps = true;
      pairs[name]["pose_map"] = {
          {"left", matrix_json(r.calibration.pose_map->left)},
          {"right", matrix_json(r.calibration.pose_map->right)},
          {"train_samples", r.pose_train_samples},
          {"relative_rms", {{"before", r.pose_rms_before}, {"after", r.pose_rms_after}}}};
    }
  }
  json doc = {{"format", pose_maps ? kCalibrationFormatPoseMap : kCalibrationFormat}, {"method", f.method},
              {"estimator", f.estimator},     {"max_distance_m", f.max_distance_m},
              {"training", f.training},       {"pairs", pairs}};
  if (!f.rig_fingerprint.empty()) doc["rig_fingerprint"] = f.rig_fingerprint;
  if (!f.rig_hardware.empty()) {
    json hw = json::object();
    for (const auto& [name, value] : f.rig_hardware) hw[name] = value;
    doc["rig_hardware"] = hw;
  }
  // nlohmann writes 17 significant digits: the weights round-trip exactly.
  return doc.dump(2) + "\n";
}

void write_calibration_file(const std::string& path, const CalibrationFile& f,
                            const std::vector<std::string>& inputs, bool force) {
  write_text_output(path, calibration_text(f), inputs, force, FileKind::kJson, "calibration");
}

std::vector<std::optional<PairCalibration>> calibration_for_rig(
    const CalibrationFile& file, const std::string& file_path, const Rig& rig,
    const std::string& rig_path, std::vector<std::string>* uncalibrated) {
  const auto names = pair_names(rig);
  for (const auto& [name, r] : file.pairs)
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw Error(file_path + ": pair " + name + " is not a pair of " + rig_path +
                  " (a calibration of another rig?)");
  std::vector<std::optional<PairCalibration>> out(names.size());
  for (std::size_t p = 0; p < names.size(); ++p) {
    const auto it = file.pairs.find(names[p]);
    if (it != file.pairs.end())
      out[p] = it->second.calibration;
    else if (uncalibrated)
      uncalibrated->push_back(names[p]);
  }
  return out;
}

std::string rig_mismatch(const CalibrationFile& file, const std::string& file_origin,
                         const Rig& rig, const std::string& rig_origin) {
  if (file.rig_fingerprint.empty() || rig_fingerprint_matches(file.rig_fingerprint, rig)) return {};
  const std::string here = rig_fingerprint(rig);
  std::string differs;
  if (!file.rig_hardware.empty()) {
    std::map<std::string, std::string> trained;
    for (const auto& [name, value] : file.rig_hardware) trained[name] = value;
    int named = 0, more = 0;
    for (const auto& [name, value] : rig_hardware_fields(rig)) {
      const auto it = trained.find(name);
      const std::string was = it == trained.end() ? "absent" : "\"" + it->second + "\"";
      if (it != trained.end() && it->second == value) continue;
      if (named == 3) {
        ++more;
        continue;
      }
      differs += std::string(named++ ? "; " : "") + name + ": " + was + " in the calibration, \"" +
                 value + "\" here";
    }
    if (!differs.empty() && more > 0) differs += "; and " + std::to_string(more) + " more";
    if (differs.empty()) differs = "the rig has fewer nodes than the calibration's";
  }
  return file_origin + " was trained on another rig (fingerprint " + file.rig_fingerprint +
         ") than " + rig_origin + " (" + here + ")" +
         (differs.empty() ? ": another physical rig, or sensors re-characterized since"
                          : ": " + differs) +
         "; its weights may not fit";
}

ResolvedCalibration resolve_calibration(const std::string& path, const std::string& stored_text,
                                        const std::string& stored_origin, const Rig& rig,
                                        const std::string& rig_origin) {
  ResolvedCalibration out;
  out.pairs.assign(static_cast<std::size_t>(rig.pair_count()), std::nullopt);
  if (path.empty() && stored_text.empty()) return out;
  out.text = path.empty() ? stored_text : read_calibration_text(path);
  out.origin = path.empty() ? stored_origin : path;
  const CalibrationFile file = parse_calibration(out.text, out.origin);
  std::vector<std::string> uncalibrated;
  out.pairs = calibration_for_rig(file, out.origin, rig, rig_origin, &uncalibrated);
  for (const auto& name : uncalibrated)
    out.warnings.push_back(out.origin + ": has no weights for " + name +
                           ", which stays uncalibrated");
  out.rig_mismatch = rig_mismatch(file, out.origin, rig, rig_origin);
  out.estimator = file.estimator;
  if (file.rig_fingerprint.empty())
    out.warnings.push_back(out.origin +
                           ": carries no rig fingerprint (written before metrack 0.2): cannot "
                           "check that it was trained on " +
                           rig_origin);
  return out;
}

}  // namespace metrack::io
