#include "core/characterization/characterize.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.h"

namespace metrack::characterization {

namespace {
constexpr std::size_t kBlock = 4096;  // samples converted to volts per Welch push

// "RMS -87.3 dBFS", or for a channel of zeros "silence (digital zero)"
// (20 log10 of 0 has no value: -6000 dBFS was printed before).
std::string rms_text(double rms) {
  if (!(rms > 0.0)) return "silence (digital zero)";
  char buf[48];
  std::snprintf(buf, sizeof buf, "RMS %.1f dBFS", 20.0 * std::log10(rms));
  return buf;
}

CharacterizerConfig checked(const CharacterizerConfig& c) {
  if (!(c.reference_sensitivity_v_per_t > 0.0) || !std::isfinite(c.reference_sensitivity_v_per_t))
    throw Error("characterization: reference sensitivity " +
                std::to_string(c.reference_sensitivity_v_per_t) + " V/T must be positive");
  if (!(c.sensor_full_scale_v > 0.0) || !(c.reference_full_scale_v > 0.0))
    throw Error("characterization: channel full scales must be positive");
  return c;
}
}  // namespace

Characterizer::Characterizer(const CharacterizerConfig& config)
    : config_(checked(config)), welch_(config.welch, 2) {
  block_y_.reserve(kBlock);
  block_v_.reserve(kBlock);
}

void Characterizer::take(float sensor, float reference) {
  if (std::abs(sensor) >= config_.clip_level) ++clipped_sensor_;
  if (std::abs(reference) >= config_.clip_level) ++clipped_reference_;
  sum_sq_sensor_ += static_cast<double>(sensor) * sensor;
  sum_sq_reference_ += static_cast<double>(reference) * reference;
  block_y_.push_back(config_.sensor_full_scale_v * sensor);
  block_v_.push_back(config_.reference_full_scale_v * reference);
  ++frames_;
}

void Characterizer::flush() {
  // Every push hands all its samples on, so the spectra never lag the input.
  welch_.push(block_y_, block_v_);
  block_y_.clear();
  block_v_.clear();
}

void Characterizer::push(std::span<const float> sensor, std::span<const float> reference) {
  if (sensor.size() != reference.size())
    throw Error("characterization: sensor and reference blocks of unequal length");
  for (std::size_t i = 0; i < sensor.size(); ++i) {
    take(sensor[i], reference[i]);
    if (block_y_.size() == kBlock) flush();
  }
  flush();
}

void Characterizer::push_interleaved(const float* frames, std::size_t frame_count,
                                     int channel_count, int sensor_channel, int reference_channel) {
  if (sensor_channel < 0 || sensor_channel >= channel_count || reference_channel < 0 ||
      reference_channel >= channel_count || sensor_channel == reference_channel)
    throw Error("characterization: sensor channel " + std::to_string(sensor_channel) +
                " and reference channel " + std::to_string(reference_channel) +
                " must be distinct channels of the " + std::to_string(channel_count));
  const auto stride = static_cast<std::size_t>(channel_count);
  for (std::size_t i = 0; i < frame_count; ++i) {
    take(frames[i * stride + sensor_channel], frames[i * stride + reference_channel]);
    if (block_y_.size() == kBlock) flush();
  }
  flush();
}

TransferEstimate Characterizer::transfer() const {
  return transfer_function(welch_.spectra(), config_.reference_sensitivity_v_per_t);
}

CharacterizationSnapshot Characterizer::snapshot() const {
  CharacterizationSnapshot s;
  s.transfer = transfer();
  s.frames = frames_;
  s.clipped_sensor_samples = clipped_sensor_;
  s.clipped_reference_samples = clipped_reference_;
  const double n = static_cast<double>(std::max<std::size_t>(frames_, 1));
  s.sensor_rms = std::sqrt(sum_sq_sensor_ / n);
  s.reference_rms = std::sqrt(sum_sq_reference_ / n);
  return s;
}

CharacterizationResult Characterizer::finish() const {
  return characterize(snapshot(), config_);
}

CharacterizationResult characterize(const CharacterizationSnapshot& s,
                                    const CharacterizerConfig& config) {
  if (s.frames == 0) throw Error("characterization: no samples");
  if (s.reference_rms < config.silent_rms)
    throw Error("characterization: the reference channel is silent (" + rms_text(s.reference_rms) +
                "): no stimulus, or the wrong channel");
  if (s.sensor_rms < config.silent_rms)
    throw Error("characterization: the ME sensor channel is silent (" + rms_text(s.sensor_rms) +
                "): sensor not connected, or the wrong channel");
  if (s.clipped_reference_samples > 0)
    throw Error("characterization: the reference channel is clipped (" +
                std::to_string(s.clipped_reference_samples) +
                " samples at full scale): lower the stimulus or the reference input gain");
  if (s.clipped_sensor_samples > 0)
    throw Error("characterization: the ME sensor channel is clipped (" +
                std::to_string(s.clipped_sensor_samples) +
                " samples at full scale): lower the stimulus or the sensor input gain");
  CharacterizationResult r;
  r.frames = s.frames;
  r.sensor_rms_v = s.sensor_rms * config.sensor_full_scale_v;
  r.reference_rms_v = s.reference_rms * config.reference_full_scale_v;
  r.transfer = s.transfer;
  r.fit = fit_sensor(r.transfer, config.fit, config.carriers_hz);
  return r;
}

}  // namespace metrack::characterization
