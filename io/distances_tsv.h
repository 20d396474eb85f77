#pragma once
// Distances TSV (docs/user/formats/formats.md#distances-tsv): header `time_s` then one column per
// pair (`A0-S0`, ... in rig order, actuator-major), metres, `n/a` where invalid.
#include <fstream>
#include <string>
#include <vector>

#include "core/rig.h"

namespace metrack::io {

std::vector<std::string> pair_names(const Rig& rig);

class DistancesWriter {
 public:
  DistancesWriter(const std::string& path, std::vector<std::string> pairs);
  void write(double time_s, const std::vector<double>& distances_m);  // NaN -> n/a
  void close();

 private:
  std::string path_;
  std::ofstream out_;
  std::size_t pairs_;
};

struct DistanceTable {
  std::vector<std::string> pairs;
  std::vector<double> time_s;
  std::vector<std::vector<double>> distance_m;  // [pair][row], NaN for n/a
  int pair_index(const std::string& name) const;
};

// Strict: time_s must increase, distances are n/a or non-negative finite
// numbers, a column name appears once. Errors name file, line and column.
DistanceTable read_distances_tsv(const std::string& path);
DistanceTable parse_distances_tsv(std::istream& in, const std::string& origin);

}  // namespace metrack::io
