#pragma once
// Named tolerances with the reason for each (notes/style: tests).
namespace metrack::test {

// Double-precision arithmetic on O(1) values over a few thousand operations.
inline constexpr double kRoundOff = 1e-12;
// Closed form vs recursive biquad: both exact in theory, see DESIGN 3 (1e-13
// measured on the design's own check); allow an order of magnitude.
inline constexpr double kClosedFormVsBiquad = 1e-12;
// Issue 2: demodulated amplitudes of six simultaneous carriers.
inline constexpr double kDemodRelative = 1e-9;

}  // namespace metrack::test
