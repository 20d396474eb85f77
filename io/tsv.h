#pragma once
// Small helpers shared by the TSV readers: split a line on tabs, parse a
// number or "n/a" with a message that names file, line and column.
#include <string>
#include <vector>

namespace metrack::io::tsv {

std::vector<std::string> split(const std::string& line);
// "n/a" -> NaN. Anything else must be a finite number; NaN spelled out is an
// error (missing samples are written n/a, docs/user/formats/formats.md).
double parse_value(const std::string& field, const std::string& path, std::size_t line,
                   const std::string& column);
// A field as quoted in a message: cut to a readable length.
std::string shown(const std::string& field);
// Fixed-point text of a value, "n/a" for NaN.
std::string format_value(double v, int decimals);

}  // namespace metrack::io::tsv
