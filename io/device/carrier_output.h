#pragma once
// What the rig's outputs play (docs/dev/architecture.md#drive-and-current-monitor): every coil's
// output channel carries a cosine at its carrier, amplitude sqrt(2) * drive_rms_v /
// output_full_scale_v in full-scale units, with zero phase at output sample 0; optionally
// band-limited noise (6-9 kHz, seeded) on a Helmholtz coil channel; every
// other channel silent. A raised-cosine fade-in starts the run and a
// fade-out of the same length ends it, so coils and amplifiers never see a
// step.
//
// The phase of each carrier is computed from the output sample counter at
// every sample, not accumulated: blocks of any size join without a seam and
// hours of output do not drift. Where f/fs is a ratio of small integers (every
// carrier of the default rig: 7425/48000 = 99/640) the counter is reduced
// modulo that period first, so the phase is exact however long it runs.
//
// Apart from PortAudio so it can be tested without sound hardware.
//
// Lifecycle: construct (checks the rig against the channel count, allocates
// everything; throws metrack::Error) -> restart() -> render() repeatedly from
// one thread (the audio callback; never allocates, locks or blocks) ->
// request_fade_out() from any thread -> faded_out() turns true once render()
// has played the whole fade-out; everything after it is silence ->
// restart() again for a new run.
#include <atomic>
#include <optional>
#include <vector>

#include "core/characterization/stimulus.h"
#include "core/rig.h"
#include "core/units.h"

namespace metrack::io {

struct HelmholtzNoiseConfig {
  int output_channel = 0;
  double rms_v = 0.0;  // at the output, volts (scaled by output_full_scale_v)
  std::uint64_t seed = 1;
  double low_hz = 6000.0;
  double high_hz = 9000.0;
};

class CarrierOutput {
 public:
  // output_channels: the channel count of the stream render() fills.
  CarrierOutput(const Rig& rig, int output_channels, double fade_s,
                std::optional<HelmholtzNoiseConfig> noise = std::nullopt);
  CarrierOutput(const CarrierOutput&) = delete;
  CarrierOutput& operator=(const CarrierOutput&) = delete;

  // Back to output sample 0: fade-in again, the noise sequence from its start.
  // Not while render() may run.
  void restart();
  // Fills frames x output_channels interleaved samples (full-scale units).
  void render(float* interleaved, int frames);
  // Safe from any thread; the fade-out starts with the next render() call.
  void request_fade_out() { fade_out_requested_.store(true, std::memory_order_release); }
  bool faded_out() const { return faded_out_.load(std::memory_order_acquire); }

  int output_channels() const { return channels_; }
  int fade_samples() const { return fade_samples_; }
  // Output samples rendered since restart(); only from the render thread.
  SampleIndex position() const { return position_; }

  struct Carrier {
    int channel = 0;
    double frequency_hz = 0.0;
    double amplitude = 0.0;          // full-scale units
    double cycles_per_sample = 0.0;  // f / fs
    SampleIndex period = 0;          // samples after which the phase repeats exactly; 0 = none
  };
  const std::vector<Carrier>& carriers() const { return carriers_; }

 private:
  double envelope(SampleIndex n) const;

  int channels_;
  int fade_samples_;
  std::vector<Carrier> carriers_;
  std::vector<double> block_phase_;  // per carrier, cycles at the block's first sample
  std::optional<int> noise_channel_;
  std::optional<characterization::BandLimitedNoise> noise_, noise_initial_;

  SampleIndex position_ = 0;
  SampleIndex fade_out_start_ = -1;  // render thread only
  std::atomic<bool> fade_out_requested_{false};
  std::atomic<bool> faded_out_{false};
};

}  // namespace metrack::io
