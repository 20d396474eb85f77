#pragma once
// A simulated gait session recorded as `metrack record --device sim --fast`
// records it (io::run_record): the tests' and tools' way to make a session
// file of a given length.
#include <algorithm>
#include <cstdint>
#include <string>

#include "io/jobs/record.h"

namespace metrack::test {

struct SimSession {
  std::string path = {};
  double seconds = 20.0;
  bool raw = false;  // frames only: small files
  std::uint64_t seed = 1;
  std::string imperfections = "default";
  std::string subject = {}, task = {}, operator_name = {};
};

inline io::RecordReport record_sim_session(const SimSession& s) {
  io::RecordOptions o;
  o.source.kind = io::SourceKind::kSimulated;
  o.source.fast = true;
  o.source.simulation.scenario = "gait";
  o.source.simulation.seed = s.seed;
  o.source.simulation.imperfections = s.imperfections;
  // The simulator outlasts the recording.
  o.source.simulation.duration_s = std::max(3600.0, s.seconds + 60.0);
  o.duration_s = s.seconds;
  o.raw = s.raw;
  o.metadata.subject = s.subject;
  o.metadata.task = s.task;
  o.metadata.operator_name = s.operator_name;
  o.out_path = s.path;
  return io::run_record(o);
}

}  // namespace metrack::test
