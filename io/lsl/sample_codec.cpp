#include "io/lsl/sample_codec.h"

#include <bit>
#include <cstring>

#include "core/error.h"

namespace metrack::lsl {
namespace {

static_assert(std::endian::native == std::endian::little,
              "metrack's LSL code sends its own byte order and announces 1234 (little-endian)");

void put_tag(std::string& out, std::optional<double> time_s) {
  if (!time_s) {
    out.push_back(static_cast<char>(kTagDeduced));
    return;
  }
  out.push_back(static_cast<char>(kTagTransmitted));
  char raw[sizeof(double)];
  std::memcpy(raw, &*time_s, sizeof raw);
  out.append(raw, sizeof raw);
}

std::vector<float> float_pattern(int count, int offset) {
  std::vector<float> v(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const auto val = static_cast<float>(static_cast<std::size_t>(k) + static_cast<std::size_t>(offset));
    v[static_cast<std::size_t>(k)] = k % 2 == 0 ? val : -val;
  }
  return v;
}

std::vector<std::string> string_pattern(int count) {
  std::vector<std::string> v;
  for (int k = 0; k < count; ++k) v.push_back(std::to_string((k + 10) * (k % 2 == 0 ? 1 : -1)));
  return v;
}

}  // namespace

void append_float_sample(std::string& out, std::optional<double> time_s, const float* values, int count) {
  put_tag(out, time_s);
  out.append(reinterpret_cast<const char*>(values), static_cast<std::size_t>(count) * sizeof(float));
}

void append_string_sample(std::string& out, std::optional<double> time_s,
                          const std::vector<std::string>& values) {
  put_tag(out, time_s);
  for (const std::string& s : values) {
    if (s.size() <= 0xFF) {
      out.push_back(static_cast<char>(1));
      out.push_back(static_cast<char>(s.size()));
    } else {
      const auto n = static_cast<std::uint32_t>(s.size());
      out.push_back(static_cast<char>(4));
      char raw[4];
      std::memcpy(raw, &n, 4);
      out.append(raw, 4);
    }
    out += s;
  }
}

std::string test_pattern_samples(const StreamInfo& info) {
  std::string out;
  for (int offset : {4, 2}) {
    if (info.format == ChannelFormat::kFloat32) {
      const std::vector<float> v = float_pattern(info.channel_count, offset);
      append_float_sample(out, kTestPatternTime_s, v.data(), info.channel_count);
    } else {
      append_string_sample(out, kTestPatternTime_s, string_pattern(info.channel_count));
    }
  }
  return out;
}

bool is_test_pattern(const Sample& s, const StreamInfo& info, int offset) {
  if (!s.time_s || *s.time_s != kTestPatternTime_s) return false;
  if (info.format == ChannelFormat::kString) return s.strings == string_pattern(info.channel_count);
  const std::vector<float> want = float_pattern(info.channel_count, offset);
  return s.values.size() == want.size() &&
         std::memcmp(s.values.data(), want.data(), want.size() * sizeof(float)) == 0;
}

SampleDecoder::SampleDecoder(ChannelFormat format, int channel_count, std::string origin)
    : format_(format), channels_(channel_count), origin_(std::move(origin)) {
  if (channel_count < 1 || channel_count > kMaxChannels)
    throw Error(origin_ + ": channel count " + std::to_string(channel_count) + " outside [1, " +
                std::to_string(kMaxChannels) + "]");
}

void SampleDecoder::feed(std::string_view bytes) {
  if (read_ > 0 && read_ * 2 > buffer_.size()) {
    buffer_.erase(0, read_);
    read_ = 0;
  }
  buffer_.append(bytes.data(), bytes.size());
}

std::optional<Sample> SampleDecoder::next() {
  std::size_t at = read_;
  const std::size_t end = buffer_.size();
  auto have = [&](std::size_t n) { return end - at >= n; };
  if (!have(1)) return std::nullopt;
  Sample s;
  const auto tag = static_cast<std::uint8_t>(buffer_[at++]);
  if (tag == kTagTransmitted) {
    if (!have(sizeof(double))) return std::nullopt;
    double t = 0;
    std::memcpy(&t, buffer_.data() + at, sizeof t);
    at += sizeof t;
    s.time_s = t;
  } else if (tag != kTagDeduced) {
    throw Error(origin_ + ": sample tag byte " + std::to_string(tag) + " (LSL 1.10 has 1 and 2 only)");
  }
  if (format_ == ChannelFormat::kFloat32) {
    const std::size_t n = static_cast<std::size_t>(channels_) * sizeof(float);
    if (!have(n)) return std::nullopt;
    s.values.resize(static_cast<std::size_t>(channels_));
    std::memcpy(s.values.data(), buffer_.data() + at, n);
    at += n;
  } else {
    for (int k = 0; k < channels_; ++k) {
      if (!have(1)) return std::nullopt;
      const auto width = static_cast<std::uint8_t>(buffer_[at++]);
      std::uint64_t len = 0;
      if (width == 1 || width == 2 || width == 4 || width == 8) {
        if (!have(width)) return std::nullopt;
        std::memcpy(&len, buffer_.data() + at, width);  // little-endian: the low bytes
        at += width;
      } else {
        throw Error(origin_ + ": string length of " + std::to_string(width) +
                    " bytes in a sample (LSL has 1, 2, 4 or 8)");
      }
      if (len > kMaxStringBytes)
        throw Error(origin_ + ": string value of " + std::to_string(len) + " bytes (more than " +
                    std::to_string(kMaxStringBytes) + ")");
      if (!have(static_cast<std::size_t>(len))) return std::nullopt;
      s.strings.emplace_back(buffer_.data() + at, static_cast<std::size_t>(len));
      at += static_cast<std::size_t>(len);
    }
  }
  read_ = at;
  return s;
}

}  // namespace metrack::lsl
