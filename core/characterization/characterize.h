#pragma once
// Characterization front end (paper 2.2; docs/dev/architecture.md#characterization): streams the
// raw samples of the ME channel and the reference channel, checks them like a lab engineer
// would (silent or clipped channels), accumulates the Welch spectra and, at the
// end, fits the sensor model (sensor_fit.h). Raw samples are in full-scale
// units (+-1.0 = the ADC's full scale); each channel has its own input gain
// (volts per full-scale unit), so clipping is judged on the raw values.
#include <cstddef>
#include <span>
#include <vector>

#include "core/characterization/sensor_fit.h"
#include "core/dsp/welch.h"

namespace metrack::characterization {

struct CharacterizerConfig {
  WelchConfig welch;
  FitConfig fit;
  double reference_sensitivity_v_per_t = 0.0;  // flat sensitivity of the reference, V/T
  double sensor_full_scale_v = 1.0;            // volts of the ME channel at sample 1.0
  double reference_full_scale_v = 1.0;         // volts of the reference channel at sample 1.0
  // |sample| >= clip_level counts as clipped (the ADC saturated there).
  double clip_level = 0.999;
  // A channel whose RMS is below this (full-scale units, -120 dBFS) is silent.
  double silent_rms = 1e-6;
  std::vector<double> carriers_hz = {7425.0, 7475.0, 7525.0, 7575.0, 7625.0, 7675.0};
};

struct CharacterizationResult {
  SensorFit fit;
  TransferEstimate transfer;
  std::size_t frames = 0;
  double sensor_rms_v = 0.0, reference_rms_v = 0.0;
};

// What a sweep has accumulated so far, as a value: the workbench shows it
// while the noise runs and fits it on another thread while averaging goes on.
struct CharacterizationSnapshot {
  TransferEstimate transfer;
  std::size_t frames = 0;
  std::size_t clipped_sensor_samples = 0, clipped_reference_samples = 0;
  double sensor_rms = 0.0, reference_rms = 0.0;  // full-scale units
};

// Checks the input and fits (Characterizer::finish on a snapshot). Throws
// metrack::Error naming the problem: a silent or clipped channel, a sweep too
// short for the resolution, no resonance in the resonance range.
CharacterizationResult characterize(const CharacterizationSnapshot& snapshot,
                                    const CharacterizerConfig& config);

class Characterizer {
 public:
  // Throws metrack::Error for a non-positive reference sensitivity or full scale.
  explicit Characterizer(const CharacterizerConfig& config);

  // Raw samples of both channels, equal lengths.
  void push(std::span<const float> sensor, std::span<const float> reference);
  // Frames of an interleaved recording.
  void push_interleaved(const float* frames, std::size_t frame_count, int channel_count,
                        int sensor_channel, int reference_channel);

  std::size_t frames() const { return frames_; }
  std::size_t segments() const { return welch_.segments(); }  // averaged so far
  std::size_t clipped_sensor_samples() const { return clipped_sensor_; }
  std::size_t clipped_reference_samples() const { return clipped_reference_; }
  TransferEstimate transfer() const;
  CharacterizationSnapshot snapshot() const;
  const CharacterizerConfig& config() const { return config_; }

  // characterize(snapshot(), config()).
  CharacterizationResult finish() const;

 private:
  void take(float sensor, float reference);
  void flush();

  CharacterizerConfig config_;
  Welch welch_;
  std::size_t frames_ = 0;
  std::size_t clipped_sensor_ = 0, clipped_reference_ = 0;
  double sum_sq_sensor_ = 0.0, sum_sq_reference_ = 0.0;
  std::vector<double> block_y_, block_v_;
};

}  // namespace metrack::characterization
