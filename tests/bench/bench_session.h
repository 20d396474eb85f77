#pragma once
// A simulated gait session for a benchmark, recorded once per process into a
// temporary folder that is removed at exit (the sessions are frames only:
// about 160 MB for an hour).
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include <unistd.h>

#include "tests/support/sim_session.h"

namespace metrack::bench {

inline const std::filesystem::path& bench_folder() {
  static const std::filesystem::path dir = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("metrack-bench-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] { std::filesystem::remove_all(bench_folder()); });
    return d;
  }();
  return dir;
}

// `spec.path` is ignored: the file is bench_folder()/name.
inline const std::string& bench_session(const std::string& name, test::SimSession spec) {
  static std::map<std::string, std::string> made;
  auto it = made.find(name);
  if (it != made.end()) return it->second;
  spec.path = (bench_folder() / name).string();
  test::record_sim_session(spec);
  return made.emplace(name, spec.path).first->second;
}

}  // namespace metrack::bench
