#pragma once
// Structure-aware mutation for the JSON fuzz targets (rig, calibration,
// annotations): byte-level mutations rarely keep a document parseable, so the
// classes that reached users (tests/fuzz/README.md) are produced on purpose
// from any parseable input:
//   - a number replaced by an extreme (0, -0, subnormals, 1e-300, 1e29,
//     1e308, -1e308, 2^63, 2^64, -1, NaN-like text is no JSON and stays out);
//   - a value wrapped in 1 to 400 levels of arrays or objects (depth bound);
//   - a member's value swapped with another member's, or a member removed;
//   - a key renamed to an empty or a non-ASCII name.
// mutate_json_structure is plain C++ (unit-tested in the replay build);
// LLVMFuzzerCustomMutator, defined only in libFuzzer builds
// (METRACK_LIBFUZZER), uses it for half the mutations and libFuzzer's own
// byte mutations (LLVMFuzzerMutate) for the rest.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace metrack::fuzz {

namespace detail {
inline void collect(nlohmann::json& v, std::vector<nlohmann::json*>& all) {
  all.push_back(&v);
  if (v.is_structured())
    for (auto& child : v) collect(child, all);
}
}  // namespace detail

// One structural mutation of `text`; false when it does not parse as JSON
// (or nests too deep to walk), leaving it unchanged.
inline bool mutate_json_structure(std::string& text, std::mt19937_64& rng) {
  // The walk below recurses: leave deeply nested inputs to byte mutations.
  int depth = 0, deepest = 0;
  for (const char c : text) {
    if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    if (c == ']' || c == '}') --depth;
  }
  if (deepest > 200) return false;
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) return false;
  std::vector<nlohmann::json*> all;
  detail::collect(doc, all);
  const auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  std::vector<nlohmann::json*> numbers, objects;
  for (auto* v : all) {
    if (v->is_number()) numbers.push_back(v);
    if (v->is_object() && !v->empty()) objects.push_back(v);
  }
  switch (pick(4)) {
    case 0: {  // an extreme number
      if (numbers.empty()) return false;
      static const double kExtremes[] = {0.0,     -0.0,    4.9e-324, 2.2e-308, 1e-300, -1e-300,
                                         1e29,    1e300,   1e308,    -1e308,   -1.0,   1e12,
                                         9.3e18,  1.9e19};
      const double x = kExtremes[pick(std::size(kExtremes))];
      *numbers[pick(numbers.size())] = x;
      break;
    }
    case 1: {  // deeper nesting
      nlohmann::json* v = all[pick(all.size())];
      const std::size_t levels = 1 + pick(400);
      const bool arrays = pick(2) == 0;
      nlohmann::json wrapped = std::move(*v);
      for (std::size_t i = 0; i < levels; ++i)
        wrapped = arrays ? nlohmann::json::array({std::move(wrapped)})
                         : nlohmann::json{{"a", std::move(wrapped)}};
      *v = std::move(wrapped);
      break;
    }
    case 2: {  // swap two members' values, or drop one
      if (objects.empty()) return false;
      nlohmann::json& obj = *objects[pick(objects.size())];
      auto a = obj.begin();
      std::advance(a, static_cast<std::ptrdiff_t>(pick(obj.size())));
      if (pick(2) == 0 || obj.size() < 2) {
        obj.erase(a);
      } else {
        auto b = obj.begin();
        std::advance(b, static_cast<std::ptrdiff_t>(pick(obj.size())));
        std::swap(*a, *b);
      }
      break;
    }
    default: {  // rename a key
      if (objects.empty()) return false;
      nlohmann::json& obj = *objects[pick(objects.size())];
      auto a = obj.begin();
      std::advance(a, static_cast<std::ptrdiff_t>(pick(obj.size())));
      nlohmann::json value = std::move(*a);
      obj.erase(a);
      obj[pick(2) == 0 ? std::string() : std::string("\xc3\xa9l\xc3\xa9ment")] = std::move(value);
      break;
    }
  }
  text = doc.dump();
  return true;
}

}  // namespace metrack::fuzz

#ifdef METRACK_LIBFUZZER
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t max_size, unsigned int seed) {
  std::mt19937_64 rng(seed);
  if (rng() % 2 == 0) {
    std::string text(reinterpret_cast<const char*>(data), size);
    if (metrack::fuzz::mutate_json_structure(text, rng) && text.size() <= max_size) {
      std::memcpy(data, text.data(), text.size());
      return text.size();
    }
  }
  return LLVMFuzzerMutate(data, size, max_size);
}
#endif
