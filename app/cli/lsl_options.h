#pragma once
// The network options every LSL command shares (docs/user/lsl.md#network): how far
// discovery reaches and which interface serves. Defined in app/cli/lsl.cpp.
#include <CLI/CLI.hpp>

#include "io/lsl/net.h"

namespace metrack::app {

// --lsl-scope machine|link|site (default machine) and --lsl-address IPV4 on `cmd`,
// written into `network` when parsed.
void add_lsl_network_options(CLI::App* cmd, lsl::NetworkOptions& network);

}  // namespace metrack::app
