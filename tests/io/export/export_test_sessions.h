#pragma once
// Simulated gait sessions for the export tests, recorded once per test
// program (a few seconds of engine time each) into a folder that lives as
// long as the program.
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "io/jobs/record.h"
#include "tests/support/temp_dir.h"

namespace metrack::test {

struct SessionSpec {
  std::string name;  // file name in the shared folder
  std::string subject, task;
  std::uint64_t seed = 1;
  double duration_s = 6.0;
};

// The path of the session `spec` describes, recorded on first use.
inline std::string recorded_session(const SessionSpec& spec) {
  static TempDir dir;
  static std::map<std::string, std::string> made;
  if (const auto it = made.find(spec.name); it != made.end()) return it->second;
  io::RecordOptions r;
  r.source.kind = io::SourceKind::kSimulated;
  r.source.fast = true;
  r.source.simulation.scenario = "gait";
  r.source.simulation.seed = spec.seed;
  r.source.simulation.duration_s = 3600;
  r.duration_s = spec.duration_s;
  r.raw = false;  // the exports read frames only; keeps the files small
  r.metadata.subject = spec.subject;
  r.metadata.task = spec.task;
  r.out_path = dir.file(spec.name);
  const io::RecordReport report = io::run_record(r);
  EXPECT_TRUE(report.closed_cleanly) << spec.name << ": " << report.end_reason;
  made[spec.name] = r.out_path;
  return r.out_path;
}

// A copy of `path` cut to half its size: a truncated session.
inline std::string truncated_copy(const std::string& path, const std::string& to) {
  std::filesystem::copy_file(path, to, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(to, std::filesystem::file_size(to) / 2);
  return to;
}

}  // namespace metrack::test
