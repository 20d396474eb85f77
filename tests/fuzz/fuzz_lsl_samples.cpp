// libFuzzer target: the sample stream after a streamfeed handshake ->
// metrack::lsl::SampleDecoder (io/lsl/sample_codec.h). The first byte chooses the
// format (bit 7: string) and channel count (1 + low 4 bits); the rest is fed in
// pieces of 1 to 64 bytes (sizes from the input itself), as recv() would give it.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/lsl/sample_codec.h"
#include "tests/fuzz/fuzz_lsl_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool strings = (data[0] & 0x80) != 0;
  const int channels = 1 + (data[0] & 0x0F);
  const std::string origin = "LSL stream 'fuzz'";
  try {
    metrack::lsl::SampleDecoder decoder(
        strings ? metrack::lsl::ChannelFormat::kString : metrack::lsl::ChannelFormat::kFloat32, channels, origin);
    std::size_t at = 1;
    while (at < size) {
      const std::size_t piece = 1 + (data[at] & 0x3F);
      const std::size_t n = piece < size - at ? piece : size - at;
      decoder.feed(std::string_view(reinterpret_cast<const char*>(data) + at, n));
      at += n;
      while (auto s = decoder.next()) {
        if (strings ? s->strings.size() != static_cast<std::size_t>(channels)
                    : s->values.size() != static_cast<std::size_t>(channels))
          __builtin_trap();
      }
    }
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_lsl_error(e, origin);
  }
  return 0;
}
