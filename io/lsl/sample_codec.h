#pragma once
// The binary samples of LSL data protocol 1.10 (docs/dev/decisions/0036-lsl-protocol-110.md#samples):
// a tag byte (1: time stamp deduced by the receiver, 2: an 8-byte double follows), then
// the channel values in the byte order the handshake agreed (metrack: always its own,
// little-endian, "Byte-Order: 1234"); a string value is a length-of-length byte (1, 4
// or 8), the length, then the bytes.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/lsl/stream_info.h"

namespace metrack::lsl {

inline constexpr std::uint8_t kTagDeduced = 1;
inline constexpr std::uint8_t kTagTransmitted = 2;
inline constexpr double kTestPatternTime_s = 123456.789;
inline constexpr std::size_t kMaxStringBytes = 1 << 20;  // one string value read

// Appends one float32 sample; no time stamp (the receiver deduces it) when `time_s` is empty.
void append_float_sample(std::string& out, std::optional<double> time_s, const float* values, int count);
void append_string_sample(std::string& out, std::optional<double> time_s,
                          const std::vector<std::string>& values);

// The two test-pattern samples (offsets 4 then 2) liblsl sends after the handshake
// and checks before it takes any sample (liblsl's sample::assign_test_pattern).
std::string test_pattern_samples(const StreamInfo& info);

struct Sample {
  std::optional<double> time_s;  // empty: deduced (previous + 1/rate)
  std::vector<float> values;        // float32 streams
  std::vector<std::string> strings;  // string streams
};

// Reads samples from a byte stream that arrives in pieces. Throws metrack::Error
// naming `origin` on a bad tag or a string longer than kMaxStringBytes: such a stream
// violates its own info and is dropped.
class SampleDecoder {
 public:
  SampleDecoder(ChannelFormat format, int channel_count, std::string origin);
  void feed(std::string_view bytes);
  // The next whole sample, or nullopt until more bytes arrive.
  std::optional<Sample> next();
  std::size_t buffered_bytes() const { return buffer_.size() - read_; }

 private:
  ChannelFormat format_;
  int channels_;
  std::string origin_;
  std::string buffer_;
  std::size_t read_ = 0;
};

// True when `a` and `b` are liblsl's test pattern (same time stamp and values).
bool is_test_pattern(const Sample& s, const StreamInfo& info, int offset);

}  // namespace metrack::lsl
