#include "io/tsv.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace metrack::io::tsv {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  std::string s = line;
  if (!s.empty() && s.back() == '\r') s.pop_back();  // files from Windows tools
  while (true) {
    const std::size_t tab = s.find('\t', start);
    out.push_back(s.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) break;
    start = tab + 1;
  }
  return out;
}

double parse_value(const std::string& field, const std::string& path, std::size_t line,
                   const std::string& column) {
  if (field == "n/a") return std::nan("");
  double v = 0.0;
  const char* begin = field.data();
  const char* end = begin + field.size();
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  const std::string where = path + ": line " + std::to_string(line) + ", column " + column;
  if (ec != std::errc() || ptr != end) {
    throw Error(where + ": \"" + shown(field) +
                "\" is not a number (write n/a for a missing value)");
  }
  if (!std::isfinite(v))
    throw Error(where + ": " + shown(field) +
                " is not a finite number (write n/a for a missing value)");
  return v;
}

std::string shown(const std::string& field) {
  return field.size() > 40 ? field.substr(0, 37) + "..." : field;
}

std::string format_value(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace metrack::io::tsv
