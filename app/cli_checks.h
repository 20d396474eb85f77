#pragma once
// Checks of command-line option values, built from core/plausible_range.h so
// that an option refuses what a file refuses, in the same words. CLI11 runs
// them on the text before converting it: "--seed -1" is refused instead of
// wrapping to 18446744073709551615.
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>

#include <CLI/CLI.hpp>

#include "core/plausible_range.h"

namespace metrack::app {

// A number inside the range r: "--fc: 30000000 is outside the plausible range
// of center_frequency_hz, [10, 192000] Hz (...)". inf, nan and 1e400 are
// outside every range.
inline CLI::Validator plausible(const PlausibleRange& r) {
  return CLI::Validator(
      [r](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size())
          return "\"" + text + "\" is not a number";
        if (in_range(r, v)) return {};
        // A quantity that cannot be negative: say so first.
        const std::string sign = r.min >= 0.0 && v <= 0.0 ? " is not a positive number, and" : "";
        return text + sign + " is outside the plausible range of " + std::string(r.key) + ", " +
               describe_range(r) + " (" + std::string(r.why) + ")";
      },
      describe_range(r));
}

// The same, where 0 also means "no limit" (record --duration 0: until the
// source ends).
inline CLI::Validator zero_or_plausible(const PlausibleRange& r) {
  CLI::Validator inner = plausible(r);
  return CLI::Validator(
      [inner](std::string& text) mutable -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (!text.empty() && end == text.c_str() + text.size() && v == 0.0) return {};
        return inner(text);
      },
      "0 or " + describe_range(r));
}

// The largest seed: seeds are stored and printed as signed 64-bit integers
// elsewhere (sessions, JSON), so the unsigned top half is refused too.
inline constexpr std::uint64_t kMaxSeed =
    static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());

// A seed: the integers 0 to 2^63-1, written in decimal digits only.
inline CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const char* b = text.data();
        const char* e = b + text.size();
        const auto [p, ec] = std::from_chars(b, e, v);
        if (text.empty() || ec != std::errc() || p != e || v > kMaxSeed)
          return "\"" + text +
                 "\" is not a seed: an integer from 0 to 9223372036854775807 (2^63-1)";
        return {};
      },
      "0 to 2^63-1");
}

// A count of worker threads: more than 256 is a typo (each costs a stack and
// a pair's working set), and the system refuses thread creation long before
// 100000 (which aborted the program).
inline constexpr int kMaxThreads = 256;
inline CLI::Validator thread_count(int min = 1) {
  return CLI::Range(min, kMaxThreads);
}

}  // namespace metrack::app
