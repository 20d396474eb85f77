#pragma once
// Units and shared scalar types of the signal chain.
#include <cstdint>
#include <numbers>

namespace metrack {

// One signed 64-bit type serves as sample position and sample count (as in
// Sonic Visualiser's sv_frame_t): differences of positions are counts, and a
// count may be negative while computing. Index 0 is the first sample of the
// recording; `end` always means one past the last sample.
using SampleIndex = std::int64_t;

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Vacuum permeability in T*m/A (CODATA 2018).
inline constexpr double kMu0 = 1.25663706212e-6;

constexpr double deg_to_rad(double deg) { return deg * (kPi / 180.0); }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / kPi); }

// Decibel <-> linear amplitude ratio.
double db_to_amplitude(double db);
double amplitude_to_db(double ratio);

}  // namespace metrack
