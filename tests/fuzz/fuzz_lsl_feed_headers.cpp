// libFuzzer target: a streamfeed request head (what an outlet reads) and a streamfeed
// response head (what an inlet reads) -> metrack::lsl::head_end, parse_feed_request,
// parse_feed_response (io/lsl/protocol.h).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/lsl/protocol.h"
#include "tests/fuzz/fuzz_lsl_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    if (const auto end = metrack::lsl::head_end(bytes)) {
      if (*end > bytes.size()) __builtin_trap();
    }
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_lsl_error(e, "");
  }
  try {
    (void)metrack::lsl::parse_feed_request(bytes);
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_lsl_error(e, "");
  }
  try {
    (void)metrack::lsl::parse_feed_response(bytes);
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_lsl_error(e, "");
  }
  return 0;
}
