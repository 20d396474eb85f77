#pragma once
// Small file helpers for tests: a file's bytes, and a minimal WAV of a given
// shape (for inputs libsndfile must read but metrack must refuse).
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

namespace metrack::test {

inline std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A canonical WAV: `channels` x `frames` samples of `fill` bytes, 16-bit PCM
// (format 1) or 32-bit float (format 3), at `rate_hz`.
inline void write_wav(const std::string& path, std::uint16_t channels, std::uint32_t rate_hz,
                      std::uint32_t frames, std::uint16_t format = 3, char fill = '\0') {
  std::ofstream o(path, std::ios::binary);
  const auto u32 = [&](std::uint32_t v) { o.write(reinterpret_cast<const char*>(&v), 4); };
  const auto u16 = [&](std::uint16_t v) { o.write(reinterpret_cast<const char*>(&v), 2); };
  const std::uint16_t bytes_per_sample = format == 3 ? 4 : 2;
  const std::uint32_t block = channels * bytes_per_sample, bytes = frames * block;
  o.write("RIFF", 4);
  u32(36 + bytes);
  o.write("WAVE", 4);
  o.write("fmt ", 4);
  u32(16);
  u16(format);
  u16(channels);
  u32(rate_hz);
  u32(rate_hz * block);
  u16(static_cast<std::uint16_t>(block));
  u16(static_cast<std::uint16_t>(8 * bytes_per_sample));
  o.write("data", 4);
  u32(bytes);
  o << std::string(bytes, fill);
}

}  // namespace metrack::test
