// libFuzzer target: datagrams an inlet or resolver reads -> metrack::lsl::parse_timedata_reply
// (LSL:timedata answers) and split_shortinfo_reply (shortinfo answers) (io/lsl/protocol.h).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/lsl/protocol.h"
#include "tests/fuzz/fuzz_lsl_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const metrack::lsl::TimedataReply r = metrack::lsl::parse_timedata_reply(bytes);
    if (!std::isfinite(r.t0_s) || !std::isfinite(r.t1_s) || !std::isfinite(r.t2_s)) __builtin_trap();
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_lsl_error(e, "");
  }
  try {
    (void)metrack::lsl::split_shortinfo_reply(bytes);
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_lsl_error(e, "");
  }
  return 0;
}
