#pragma once
// A copy of a reference TSV with every time stamp moved by dt_s: a motion
// capture system whose clock runs apart from the audio interface's (the
// alignment tests of calibrate and the calibration wizard).
#include <cstdio>
#include <fstream>
#include <string>

namespace metrack::test {

inline void shift_reference(const std::string& from, const std::string& to, double dt_s) {
  std::ifstream in(from);
  std::ofstream out(to);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header || line.empty() || line[0] == '#') {
      out << line << "\n";
      header = header && line.rfind("time_s", 0) != 0;
      continue;
    }
    const std::size_t tab = line.find('\t');
    char t[32];
    std::snprintf(t, sizeof t, "%.6f", std::stod(line.substr(0, tab)) + dt_s);
    out << t << line.substr(tab) << "\n";
  }
}

}  // namespace metrack::test
