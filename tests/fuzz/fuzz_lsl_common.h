#pragma once
// Shared by the LSL network-input fuzz targets (fuzz_lsl_*.cpp): the stream info the
// query and sample targets run against, and the error contract of io/lsl's parsers
// (a metrack::Error whose message says it is LSL's and, where one is given, names
// the origin: the peer or stream).
#include <cstdio>
#include <string>

#include "core/error.h"
#include "io/lsl/stream_info.h"
#include "tests/fuzz/fuzz_common.h"

namespace metrack::fuzz {

inline void check_lsl_error(const metrack::Error& e, const std::string& origin) {
  const std::string msg = e.what();
  if (verbose()) std::fprintf(stderr, "fuzz: metrack::Error: %s\n", msg.c_str());
  if (msg.rfind("LSL", 0) != 0 || msg.find(origin) == std::string::npos) {
    std::fprintf(stderr, "fuzz: metrack::Error neither LSL's nor naming \"%s\": %s\n", origin.c_str(), msg.c_str());
    __builtin_trap();
  }
}

inline const lsl::StreamInfo& lsl_example_info() {
  static const lsl::StreamInfo info = [] {
    lsl::StreamInfo s;
    s.name = "metrack-distances";
    s.type = "Distances";
    s.channel_count = 2;
    s.nominal_srate_hz = 93.75;
    s.source_id = "rig";
    s.uid = "00000000-0000-0000-0000-000000000000";
    s.channels = {{"A0-S0", "metres", "Distance", {}}, {"A0-S1", "metres", "Distance", {}}};
    s.desc_fields = {{"estimator", "matched"}};
    return s;
  }();
  return info;
}

}  // namespace metrack::fuzz
