#include "io/json_reader.h"

#include <algorithm>
#include <climits>
#include <cmath>

#include "core/error.h"

namespace metrack::io {

using nlohmann::json;

namespace {

// A value as it appears in a message: its JSON text, cut to a readable length.
std::string shown(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

}  // namespace

void JsonReader::fail(const std::string& path, const std::string& what) const {
  throw Error(origin_ + ": " + (path.empty() ? std::string("(document)") : path) + ": " + what);
}

const json& JsonReader::member(const json& obj, const std::string& path, const char* key) const {
  if (!obj.is_object()) fail(path, "expected an object, got " + shown(obj));
  const auto it = obj.find(key);
  if (it == obj.end()) fail(join(path, key), "missing");
  return *it;
}

bool JsonReader::has(const json& obj, const std::string& path, const char* key) const {
  if (!obj.is_object()) fail(path, "expected an object, got " + shown(obj));
  return obj.contains(key);
}

double JsonReader::number(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (!v.is_number()) fail(join(path, key), "expected a number, got " + shown(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(join(path, key), "not a finite number");
  return d;
}

double JsonReader::number_or(const json& obj, const std::string& path, const char* key,
                             double fallback) const {
  return has(obj, path, key) ? number(obj, path, key) : fallback;
}

int JsonReader::integer(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (!v.is_number_integer()) fail(join(path, key), "expected an integer, got " + shown(v));
  // get<int>() would wrap 1e12 silently.
  if (v.is_number_unsigned() ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT_MAX)
                             : (v.get<std::int64_t>() > INT_MAX || v.get<std::int64_t>() < INT_MIN))
    fail(join(path, key), v.dump() + " is out of range");
  return v.get<int>();
}

int JsonReader::integer_or(const json& obj, const std::string& path, const char* key,
                           int fallback) const {
  return has(obj, path, key) ? integer(obj, path, key) : fallback;
}

std::string JsonReader::text(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (!v.is_string()) fail(join(path, key), "expected a string, got " + shown(v));
  return v.get<std::string>();
}

std::string JsonReader::text_or(const json& obj, const std::string& path, const char* key) const {
  return has(obj, path, key) ? text(obj, path, key) : std::string();
}

const json& JsonReader::array(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (!v.is_array()) fail(join(path, key), "expected an array, got " + shown(v));
  return v;
}

const json& JsonReader::object(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (!v.is_object()) fail(join(path, key), "expected an object, got " + shown(v));
  return v;
}

double JsonReader::number_at(const json& arr, const std::string& path, std::size_t i) const {
  const json& v = arr.at(i);
  if (!v.is_number()) fail(index(path, i), "expected a number, got " + shown(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(index(path, i), "not a finite number");
  return d;
}

}  // namespace metrack::io
