#include "io/distances_tsv.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/plausible_range.h"
#include "io/input_file.h"
#include "io/tsv.h"

namespace metrack::io {

std::vector<std::string> pair_names(const Rig& rig) {
  std::vector<std::string> out;
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t s = 0; s < rig.sensors.size(); ++s)
      out.push_back(rig.pair_name(static_cast<int>(a), static_cast<int>(s)));
  return out;
}

DistancesWriter::DistancesWriter(const std::string& path, std::vector<std::string> pairs)
    : path_(path), out_(path), pairs_(pairs.size()) {
  if (!out_) throw Error(path + ": cannot write distances");
  out_ << "time_s";
  for (const auto& p : pairs) out_ << '\t' << p;
  out_ << '\n';
}

void DistancesWriter::write(double time_s, const std::vector<double>& d) {
  out_ << tsv::format_value(time_s, 6);
  for (std::size_t p = 0; p < pairs_; ++p) out_ << '\t' << tsv::format_value(d[p], 7);
  out_ << '\n';
}

void DistancesWriter::close() {
  out_.close();
  if (!out_) throw Error(path_ + ": write failed");
}

int DistanceTable::pair_index(const std::string& name) const {
  const auto it = std::find(pairs.begin(), pairs.end(), name);
  return it == pairs.end() ? -1 : static_cast<int>(it - pairs.begin());
}

DistanceTable read_distances_tsv(const std::string& path) {
  std::ifstream in = open_input(path, "distances table");
  return parse_distances_tsv(in, path);
}

DistanceTable parse_distances_tsv(std::istream& in, const std::string& path) {
  std::string line;
  if (!std::getline(in, line)) {
    check_read_ok(in, path);
    throw Error(path + ": empty distances file");
  }
  const auto header = tsv::split(line);
  if (header.empty() || header[0] != "time_s")
    throw Error(path + ": the first column must be time_s, found \"" +
                tsv::shown(header.empty() ? "" : header[0]) + "\"");
  for (std::size_t c = 1; c < header.size(); ++c)
    for (std::size_t d = 1; d < c; ++d)
      if (header[c] == header[d])
        throw Error(path + ": column " + tsv::shown(header[c]) + " appears twice");
  DistanceTable t;
  t.pairs.assign(header.begin() + 1, header.end());
  t.distance_m.resize(t.pairs.size());
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto f = tsv::split(line);
    if (f.size() != header.size())
      throw Error(path + ": line " + std::to_string(line_no) + " has " + std::to_string(f.size()) +
                  " fields, the header " + std::to_string(header.size()));
    const double time = tsv::parse_value(f[0], path, line_no, "time_s");
    if (std::isnan(time))
      throw Error(path + ": line " + std::to_string(line_no) + ": time_s is n/a");
    check_range(range::kTimeS, time, path + ": line " + std::to_string(line_no) + ": time_s");
    if (!t.time_s.empty() && time <= t.time_s.back())
      throw Error(path + ": line " + std::to_string(line_no) + ": time_s " + tsv::shown(f[0]) +
                  " does not increase");
    t.time_s.push_back(time);
    for (std::size_t p = 0; p < t.pairs.size(); ++p) {
      const double d = tsv::parse_value(f[p + 1], path, line_no, header[p + 1]);
      if (d < 0.0)
        throw Error(path + ": line " + std::to_string(line_no) + ", column " + header[p + 1] +
                    ": " + tsv::shown(f[p + 1]) + " is negative, not a distance");
      // n/a (NaN) is a missing estimate; any number must be a distance.
      if (!std::isnan(d))
        check_range(range::kDistanceM, d,
                    path + ": line " + std::to_string(line_no) + ", column " + header[p + 1]);
      t.distance_m[p].push_back(d);
    }
  }
  check_read_ok(in, path);
  return t;
}

}  // namespace metrack::io
