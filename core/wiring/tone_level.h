#pragma once
// The level of one tone on one channel of a recording (docs/dev/decisions/0034-the-wiring-check.md):
// a Hann-windowed single-frequency DFT over windows of `window` samples, hop window/4, scaled so
// that a cosine of amplitude A gives A (a full-scale sine, amplitude 1, is 0 dBFS). The level is
// the loudest window's: the tone needs to fill only one window of the recording, wherever the
// device's latency put it, and the noise floor is measured by the same rule, so that the two
// compare like with like.
#include <cstdint>
#include <vector>

namespace metrack::wiring {

// Amplitude at `frequency_hz` of channel `channel` of `frames` interleaved frames of `channels`
// channels, in full-scale units (loudest window). Fewer frames than one window: the whole
// recording is one window. Zero frames: 0.
double tone_amplitude(const float* interleaved, int channels, int channel, std::int64_t frames,
                      double frequency_hz, double sample_rate_hz, int window);

// The largest |sample| of one channel (0 exactly for a channel of digital zeros).
double peak_abs(const float* interleaved, int channels, int channel, std::int64_t frames);

// 20 log10(amplitude); -infinity for 0.
double to_dbfs(double amplitude);

}  // namespace metrack::wiring
