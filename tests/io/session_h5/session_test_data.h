#pragma once
// Deterministic session contents for the session_h5 tests and their helper
// process: every value is a function of its index, so that a reader (in this
// or another process) can check any row exactly without a copy of the data.
#include <bit>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "io/session_h5/session_types.h"

namespace metrack::test::session {

inline io::SessionLayout test_layout(bool raw = true, int channels = 16) {
  io::SessionLayout layout;
  layout.sample_rate_hz = 48000.0;
  layout.frame_size = 512;
  layout.input_channels = channels;
  layout.coils = 6;
  layout.pair_names = {"A0-S0", "A0-S1", "A0-S2", "A1-S0", "A1-S1", "A1-S2"};
  layout.raw = raw;
  layout.rig_json = R"({"format": "metrack-rig/1", "sample_rate_hz": 48000, "frame_size": 512,)"
                    "\n  \"note\": \"caf\xC3\xA9 \xE2\x80\x94 unicode kept\"}";
  return layout;
}

inline io::SessionMetadata test_metadata() {
  return {"subject-07",
          "walk",
          "J. Doe",
          "line one\nline two \xC3\xA9",
          "2024-05-01T10:00:00.000Z",
          "test-1.2.3",
          "replay:walk \xC3\xA9.h5"};
}

// splitmix64: a bijective hash, so neighbouring indices give unrelated bits.
inline std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Raw sample n (instant), channel ch: a float in [-1, 1) with random mantissa
// bits, so compression cannot hide a wrong byte and bit-exactness means something.
inline float raw_value(std::int64_t n, int ch) {
  const auto bits = mix(static_cast<std::uint64_t>(n) * 64 + static_cast<std::uint64_t>(ch));
  return static_cast<float>(static_cast<std::int32_t>(bits >> 32)) * 0x1p-31f;
}

inline std::vector<float> raw_block(std::int64_t first, std::int64_t frames, int channels) {
  std::vector<float> v(static_cast<std::size_t>(frames * channels));
  for (std::int64_t n = 0; n < frames; ++n) {
    for (int ch = 0; ch < channels; ++ch) v[n * channels + ch] = raw_value(first + n, ch);
  }
  return v;
}

inline double unit(std::uint64_t seed) {
  return static_cast<double>(mix(seed) >> 11) * 0x1p-53;
}

// One frame's values, owning the storage the FrameRecord views.
struct TestFrame {
  std::int64_t end_sample = 0;
  double time_s = 0.0;
  std::vector<double> distance, field, phase, reference, pose_position, pose_rotation;
  std::vector<std::uint8_t> reason;
  std::vector<std::complex<double>> current;

  io::FrameRecord record() const {
    return {end_sample, time_s,  distance,  reason,        field,
            phase,      current, reference, pose_position, pose_rotation};
  }
};

// Frame i. NaN distances (reason 5 = no signal) and NaN references follow
// patterns; `with_reference` = false leaves the reference empty (file: NaN).
inline TestFrame make_frame(const io::SessionLayout& layout, std::int64_t i,
                            bool with_reference = true) {
  const int P = layout.pairs();
  const auto u = static_cast<std::uint64_t>(i) << 20;
  TestFrame f;
  f.end_sample = (i + 4) * layout.frame_size;
  f.time_s = (static_cast<double>(f.end_sample) - 960.5) / layout.sample_rate_hz;
  for (int p = 0; p < P; ++p) {
    const bool invalid = (i + p) % 7 == 0;
    f.distance.push_back(invalid ? std::numeric_limits<double>::quiet_NaN()
                                 : 0.05 + 0.5 * unit(u + 100 + p));
    f.reason.push_back(invalid ? 5 : 0);
    f.phase.push_back(unit(u + 200 + p) - 0.5);
    if (with_reference) {
      f.reference.push_back((i + p) % 11 == 3 ? std::numeric_limits<double>::quiet_NaN()
                                              : 0.04 + 0.6 * unit(u + 300 + p));
    }
    for (int k = 0; k < 9; ++k) f.field.push_back(2.0 * unit(u + 1000 + 9 * p + k) - 1.0);
    // A pose on some pairs only, NaN on the others (as for data phases).
    const bool pose = (i + p) % 5 != 1;
    for (int k = 0; k < 3; ++k)
      f.pose_position.push_back(pose ? unit(u + 2000 + 3 * p + k) - 0.5
                                     : std::numeric_limits<double>::quiet_NaN());
    for (int k = 0; k < 9; ++k)
      f.pose_rotation.push_back(pose ? 2.0 * unit(u + 3000 + 9 * p + k) - 1.0
                                     : std::numeric_limits<double>::quiet_NaN());
  }
  for (int c = 0; c < layout.coils; ++c) {
    f.current.emplace_back(0.2 * unit(u + 400 + c), -0.2 * unit(u + 500 + c));
  }
  return f;
}

inline std::string event_label(std::int64_t k) {
  return "event " + std::to_string(k);
}

// Bitwise equality: NaN == NaN, and -0.0 != 0.0.
inline bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace metrack::test::session
