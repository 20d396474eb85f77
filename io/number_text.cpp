#include "io/number_text.h"

#include <array>
#include <charconv>
#include <cmath>

namespace metrack::io {

std::string format_number(double v) {
  if (std::isnan(v)) return "n/a";
  // 32 bytes hold the longest shortest-round-trip double ("-2.2250738585072014e-308").
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

}  // namespace metrack::io
