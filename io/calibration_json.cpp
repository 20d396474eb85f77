#include "io/calibration_json.h"

#include <cmath>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/units.h"
#include "io/distances_tsv.h"

namespace metrack::io {

using nlohmann::json;

std::string read_calibration_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open calibration");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

CalibrationFile read_calibration_file(const std::string& path) {
  return parse_calibration(read_calibration_text(path), path);
}

std::string resolve_calibration(const std::string& path, const std::string& stored_text,
                                const std::string& stored_origin, const Rig& rig,
                                const std::string& rig_origin,
                                std::vector<std::optional<PairCalibration>>& out,
                                std::vector<std::string>* warnings) {
  const std::string text = path.empty() ? stored_text : read_calibration_text(path);
  if (text.empty()) return text;
  const std::string& origin = path.empty() ? stored_origin : path;
  std::vector<std::string> uncalibrated;
  out = calibration_for_rig(parse_calibration(text, origin), origin, rig, rig_origin, &uncalibrated);
  if (warnings)
    for (const auto& name : uncalibrated)
      warnings->push_back(origin + ": has no weights for " + name + ", which stays uncalibrated");
  return text;
}

CalibrationFile parse_calibration(const std::string& text, const std::string& path) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error(path + ": not valid JSON (" + e.what() + ")");
  }
  auto fail = [&](const std::string& key, const std::string& what) -> void {
    throw Error(path + ": " + key + ": " + what);
  };
  if (!doc.is_object() || !doc.contains("format")) fail("format", "missing");
  if (doc["format"] != kCalibrationFormat)
    fail("format", doc["format"].dump() + ", expected \"" + kCalibrationFormat + "\"");
  CalibrationFile f;
  if (doc.contains("method") && doc["method"].is_string()) f.method = doc["method"];
  if (doc.contains("max_distance_m") && doc["max_distance_m"].is_number())
    f.max_distance_m = doc["max_distance_m"];
  if (doc.contains("training") && doc["training"].is_array())
    for (const auto& t : doc["training"])
      if (t.is_string()) f.training.push_back(t);
  if (!doc.contains("pairs") || !doc["pairs"].is_object()) fail("pairs", "missing");
  for (const auto& [name, p] : doc["pairs"].items()) {
    const std::string key = "pairs." + name;
    PairCalibrationRecord r;
    if (!p.contains("weights") || !p["weights"].is_array() || p["weights"].size() != 27)
      fail(key + ".weights", "expected 27 numbers");
    for (int k = 0; k < 27; ++k) {
      if (!p["weights"][k].is_number()) fail(key + ".weights[" + std::to_string(k) + "]", "not a number");
      r.calibration.weights[k] = p["weights"][k];
      if (!std::isfinite(r.calibration.weights[k]))
        fail(key + ".weights[" + std::to_string(k) + "]", "not finite");
    }
    if (!p.contains("phase_deg") || !p["phase_deg"].is_array() || p["phase_deg"].size() != 3)
      fail(key + ".phase_deg", "expected 3 x 3 numbers");
    for (int i = 0; i < 3; ++i) {
      const auto& row = p["phase_deg"][i];
      if (!row.is_array() || row.size() != 3) fail(key + ".phase_deg", "expected 3 x 3 numbers");
      for (int j = 0; j < 3; ++j) {
        if (!row[j].is_number()) fail(key + ".phase_deg", "not a number");
        r.calibration.phase_rad(i, j) = deg_to_rad(row[j].get<double>());
      }
    }
    if (p.contains("train_mae_m") && p["train_mae_m"].is_object()) {
      r.train_mae_before_m = p["train_mae_m"].value("before", 0.0);
      r.train_mae_after_m = p["train_mae_m"].value("after", 0.0);
    }
    r.train_samples = p.value("train_samples", std::size_t{0});
    r.iterations = p.value("iterations", 0);
    r.stop_reason = p.value("stop_reason", std::string());
    f.pairs[name] = r;
  }
  return f;
}

void write_calibration_file(const std::string& path, const CalibrationFile& f) {
  json pairs = json::object();
  for (const auto& [name, r] : f.pairs) {
    json w = json::array(), ph = json::array();
    for (double v : r.calibration.weights) w.push_back(v);
    for (int i = 0; i < 3; ++i) {
      json row = json::array();
      for (int j = 0; j < 3; ++j) row.push_back(rad_to_deg(r.calibration.phase_rad(i, j)));
      ph.push_back(row);
    }
    pairs[name] = {{"weights", w},
                   {"phase_deg", ph},
                   {"train_mae_m", {{"before", r.train_mae_before_m}, {"after", r.train_mae_after_m}}},
                   {"train_samples", r.train_samples},
                   {"iterations", r.iterations},
                   {"stop_reason", r.stop_reason}};
  }
  const json doc = {{"format", kCalibrationFormat}, {"method", f.method},
                    {"max_distance_m", f.max_distance_m}, {"training", f.training},
                    {"pairs", pairs}};
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write calibration");
  // 17 significant digits: the weights round-trip exactly.
  out << doc.dump(2) << "\n";
  if (!out) throw Error(path + ": write failed");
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

}  // namespace metrack::io
