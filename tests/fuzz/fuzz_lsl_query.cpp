// libFuzzer target: a UDP datagram to an outlet (LSL:shortinfo with its XPath query,
// LSL:timedata) -> metrack::lsl::parse_udp_request, then the query evaluated on a
// stream info as the outlet does (io/lsl/protocol.h, io/lsl/stream_info.h).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/lsl/protocol.h"
#include "tests/fuzz/fuzz_lsl_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto request =
        metrack::lsl::parse_udp_request(std::string_view(reinterpret_cast<const char*>(data), size));
    if (request.shortinfo) (void)metrack::lsl::matches_query(metrack::fuzz::lsl_example_info(), request.shortinfo->query);
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_lsl_error(e, "");
  }
  return 0;
}
