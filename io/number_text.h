#pragma once
// Numbers as every metrack table writes them (CSV exports, the gait
// parameter table, BIDS files): locale-independent, shortest round trip.
// Below io/jobs and io/export so that both use it.
#include <string>

namespace metrack::io {

// The shortest text that reads back (strtod, from_chars) to exactly `v`;
// "n/a" for NaN. Infinities are refused by the exporters before they get here
// and are written "inf"/"-inf" by this helper.
std::string format_number(double v);

}  // namespace metrack::io
