#include "io/device/device.h"

#include <cstdio>

namespace metrack::io {

std::string DeviceHealth::to_string() const {
  char buf[160];
  std::string s;
  if (input_latency_s || output_latency_s) {
    std::snprintf(buf, sizeof buf, "input latency %.1f ms, output latency %.1f ms",
                  1e3 * input_latency_s.value_or(0.0), 1e3 * output_latency_s.value_or(0.0));
    s = buf;
    if (loopback_offset_samples) {
      std::snprintf(buf, sizeof buf, " (a loopback returns output sample n as input n + %.0f)",
                    *loopback_offset_samples);
      s += buf;
    }
  } else {
    s = "no latency (no audio host)";
  }
  std::snprintf(buf, sizeof buf, "; %llu input overflows, %llu output underflows",
                static_cast<unsigned long long>(input_overflows),
                static_cast<unsigned long long>(output_underflows));
  return s + buf;
}

}  // namespace metrack::io
