#pragma once
// LSL's clock (docs/dev/decisions/0036-lsl-protocol-110.md#clock): liblsl's local_clock()
// is the monotonic clock in seconds (std::chrono::steady_clock, CLOCK_MONOTONIC on Linux),
// so a time stamp metrack sends means the same instant to a liblsl peer on this machine,
// and a peer on another machine maps it with LSL:timedata time correction.
#include <time.h>

namespace metrack::lsl {

inline double local_clock_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

}  // namespace metrack::lsl
