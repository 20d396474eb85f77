#include "io/device/carrier_output.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/drive_level.h"
#include "core/error.h"

namespace metrack::io {

namespace {

// Smallest p <= limit with f/fs * p an integer (to 1e-9 cycles), 0 if none:
// then phase(n) = phase(n mod p) exactly.
SampleIndex exact_period(double cycles_per_sample, SampleIndex limit) {
  for (SampleIndex p = 1; p <= limit; ++p) {
    const double c = cycles_per_sample * static_cast<double>(p);
    if (std::abs(c - std::round(c)) < 1e-9) return p;
  }
  return 0;
}

std::string coil_path(std::size_t a, std::size_t j) {
  return "actuators[" + std::to_string(a) + "].coils[" + std::to_string(j) + "]";
}

}  // namespace

CarrierOutput::CarrierOutput(const Rig& rig, int output_channels, double fade_s,
                             std::optional<HelmholtzNoiseConfig> noise)
    : channels_(output_channels) {
  if (!(rig.sample_rate_hz > 0.0)) throw Error("sample_rate_hz: must be positive");
  if (!(fade_s >= 0.0) || !std::isfinite(fade_s))
    throw Error("fade: " + std::to_string(fade_s) + " s, must be >= 0");
  fade_samples_ = static_cast<int>(std::lround(fade_s * rig.sample_rate_hz));
  const auto period_limit = static_cast<SampleIndex>(std::ceil(rig.sample_rate_hz));

  if (const std::string clip = drive_clipping_problem(rig); !clip.empty()) throw Error(clip);
  std::vector<int> used(static_cast<std::size_t>(std::max(output_channels, 0)), 0);
  for (std::size_t a = 0; a < rig.actuators.size(); ++a) {
    const Actuator& act = rig.actuators[a];
    // sqrt(2) * rms is the peak of a sinusoid (core/rig.h drive_clipping_problem).
    const double amplitude = std::sqrt(2.0) * act.drive_rms_v / rig.output_full_scale_v;
    for (std::size_t j = 0; j < act.coils.size(); ++j) {
      const Coil& coil = act.coils[j];
      if (coil.output_channel < 0 || coil.output_channel >= output_channels)
        throw Error(coil_path(a, j) + ".output_channel = " + std::to_string(coil.output_channel) +
                    ": the output stream has channels 0.." + std::to_string(output_channels - 1));
      used[static_cast<std::size_t>(coil.output_channel)] = 1;
      Carrier c;
      c.channel = coil.output_channel;
      c.frequency_hz = coil.frequency_hz;
      c.amplitude = amplitude;
      c.cycles_per_sample = coil.frequency_hz / rig.sample_rate_hz;
      c.period = exact_period(c.cycles_per_sample, period_limit);
      carriers_.push_back(c);
    }
  }
  block_phase_.assign(carriers_.size(), 0.0);

  if (noise) {
    const int ch = noise->output_channel;
    if (ch < 0 || ch >= output_channels)
      throw Error("helmholtz output channel " + std::to_string(ch) +
                  ": the output stream has channels 0.." + std::to_string(output_channels - 1));
    if (used[static_cast<std::size_t>(ch)])
      throw Error("helmholtz output channel " + std::to_string(ch) +
                  " is already a coil's output_channel");
    characterization::StimulusConfig sc;
    sc.sample_rate_hz = rig.sample_rate_hz;
    sc.low_hz = noise->low_hz;
    sc.high_hz = noise->high_hz;
    sc.rms = noise->rms_v / rig.output_full_scale_v;
    sc.seed = noise->seed;
    noise_channel_ = ch;
    noise_initial_.emplace(sc);
    noise_.emplace(sc);
  }
  restart();
}

void CarrierOutput::restart() {
  position_ = 0;
  fade_out_start_ = -1;
  fade_out_requested_.store(false, std::memory_order_relaxed);
  faded_out_.store(false, std::memory_order_relaxed);
  if (noise_initial_) *noise_ = *noise_initial_;
}

double CarrierOutput::envelope(SampleIndex n) const {
  const double len = static_cast<double>(fade_samples_);
  double g = 1.0;
  if (n < fade_samples_) g = 0.5 * (1.0 - std::cos(kPi * static_cast<double>(n) / len));
  if (fade_out_start_ >= 0) {
    const SampleIndex k = n - fade_out_start_;
    if (k >= fade_samples_) return 0.0;
    // A product with the fade-in: a stop during the fade-in has no step either.
    g *= 0.5 * (1.0 + std::cos(kPi * static_cast<double>(k) / len));
  }
  return g;
}

void CarrierOutput::render(float* interleaved, int frames) {
  const auto channels = static_cast<std::size_t>(channels_);
  std::fill(interleaved, interleaved + static_cast<std::size_t>(frames) * channels, 0.0f);
  if (fade_out_start_ < 0 && fade_out_requested_.load(std::memory_order_acquire))
    fade_out_start_ = position_;
  if (faded_out_.load(std::memory_order_relaxed)) {
    position_ += frames;
    return;
  }
  for (std::size_t c = 0; c < carriers_.size(); ++c) {
    const Carrier& car = carriers_[c];
    const SampleIndex n = car.period > 0 ? position_ % car.period : position_;
    const double cycles = car.cycles_per_sample * static_cast<double>(n);
    block_phase_[c] = cycles - std::floor(cycles);
  }
  for (int k = 0; k < frames; ++k) {
    const double g = envelope(position_ + k);
    float* row = interleaved + static_cast<std::size_t>(k) * channels;
    for (std::size_t c = 0; c < carriers_.size(); ++c) {
      const Carrier& car = carriers_[c];
      double x = block_phase_[c] + car.cycles_per_sample * k;
      x -= std::floor(x);
      row[car.channel] = static_cast<float>(car.amplitude * g * std::cos(kTwoPi * x));
    }
    // The generator advances whatever the gain, so output sample n carries
    // noise sample n of the seeded sequence in every run.
    if (noise_channel_) row[*noise_channel_] = static_cast<float>(g * noise_->next());
  }
  position_ += frames;
  if (fade_out_start_ >= 0 && position_ - fade_out_start_ >= fade_samples_)
    faded_out_.store(true, std::memory_order_release);
}

}  // namespace metrack::io
