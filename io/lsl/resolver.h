#pragma once
// Finding LSL streams (liblsl's resolver, protocol 1.10): an LSL:shortinfo query sent
// to the scope's discovery addresses on port 16571 in waves, the replies parsed and
// told apart by uid (docs/user/lsl.md#network).
#include <string>
#include <vector>

#include "io/lsl/net.h"
#include "io/lsl/stream_info.h"

namespace metrack::lsl {

// liblsl's query for a property: "session_id='default' and PROP='VALUE'" (empty prop:
// every stream of the session). Throws metrack::Error when `value` holds a quote.
std::string query_for(const std::string& prop, const std::string& value);

struct Resolved {
  std::vector<StreamInfo> streams;  // v4address set to where each reply came from
  std::vector<std::string> notes;   // replies dropped, each with why and from where
};

// Queries until `timeout_s` passes, or sooner once `minimum` (> 0) streams answered.
// Throws metrack::Error when the socket cannot be opened.
Resolved resolve(const std::string& query, const NetworkOptions& network, double timeout_s, int minimum = 0);

}  // namespace metrack::lsl
