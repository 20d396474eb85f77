// libFuzzer target: a shortinfo or fullinfo message -> metrack::lsl::parse_stream_info
// (io/lsl/stream_info.h). What it accepts keeps the bounds and comes back the same
// through to_xml (a round trip that changed a field would be a finding).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "io/lsl/stream_info.h"
#include "tests/fuzz/fuzz_lsl_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string origin = "LSL reply from fuzz";
  try {
    const std::string xml(reinterpret_cast<const char*>(data), size);
    const metrack::lsl::StreamInfo info = metrack::lsl::parse_stream_info(xml, origin);
    if (info.channel_count < 1 || info.channel_count > metrack::lsl::kMaxChannels ||
        !(info.nominal_srate_hz >= 0 && info.nominal_srate_hz <= metrack::lsl::kMaxRateHz))
      __builtin_trap();
    const metrack::lsl::StreamInfo again =
        metrack::lsl::parse_stream_info(metrack::lsl::to_xml(info, true), origin);
    if (again.name != info.name || again.uid != info.uid || again.channel_count != info.channel_count ||
        again.nominal_srate_hz != info.nominal_srate_hz || again.channels.size() != info.channels.size()) {
      std::fprintf(stderr, "fuzz: stream info changed in a round trip\n");
      __builtin_trap();
    }
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_lsl_error(e, origin);
  }
  return 0;
}
