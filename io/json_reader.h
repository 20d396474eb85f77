#pragma once
// Typed, strict access to a JSON document a user gave (rig.json, calibration
// JSON, characterization JSON). Every failure is one metrack::Error that names
// the document and the key path, e.g.
//   "cal.json: pairs.A0-S0.train_mae_m.before: expected a number, got \"x\"".
// Never lets a bare nlohmann exception (type_error.302, out_of_range.406)
// reach a user.
#include <string>

#include <nlohmann/json.hpp>

#include "io/json_text.h"  // parse_json_text, kMaxJsonDepth

namespace metrack::io {

class JsonReader {
 public:
  explicit JsonReader(std::string origin) : origin_(std::move(origin)) {}

  const std::string& origin() const { return origin_; }
  [[noreturn]] void fail(const std::string& path, const std::string& what) const;

  const nlohmann::json& member(const nlohmann::json& obj, const std::string& path,
                               const char* key) const;
  bool has(const nlohmann::json& obj, const std::string& path, const char* key) const;
  double number(const nlohmann::json& obj, const std::string& path, const char* key) const;
  double number_or(const nlohmann::json& obj, const std::string& path, const char* key,
                   double fallback) const;
  int integer(const nlohmann::json& obj, const std::string& path, const char* key) const;
  int integer_or(const nlohmann::json& obj, const std::string& path, const char* key,
                 int fallback) const;
  std::string text(const nlohmann::json& obj, const std::string& path, const char* key) const;
  std::string text_or(const nlohmann::json& obj, const std::string& path, const char* key) const;
  const nlohmann::json& array(const nlohmann::json& obj, const std::string& path,
                              const char* key) const;
  const nlohmann::json& object(const nlohmann::json& obj, const std::string& path,
                               const char* key) const;
  // An element of an array that must be a number.
  double number_at(const nlohmann::json& arr, const std::string& path, std::size_t i) const;

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string index(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

 private:
  std::string origin_;
};

}  // namespace metrack::io
