#include "core/characterization/stimulus.h"

#include <cmath>
#include <complex>
#include <string>

#include "core/error.h"
#include "core/units.h"

namespace metrack::characterization {

namespace {

// Butterworth prototype: conjugate pole pair k of an even order N lies at angle
// theta_k = pi (2k + 1) / (2N) from the imaginary axis, so each second-order
// section is s^2 + a s + 1 with a = 2 sin(theta_k).
std::vector<double> pair_damping(int order) {
  std::vector<double> a;
  for (int k = 0; k < order / 2; ++k)
    a.push_back(2.0 * std::sin(kPi * (2 * k + 1) / (2.0 * order)));
  return a;
}

void check_order(int order) {
  if (order < 2 || order % 2 != 0 || order > 32)
    throw Error("stimulus: Butterworth order " + std::to_string(order) +
                " must be even and within 2..32");
}

}  // namespace

std::vector<dsp::BiquadCoefficients> butterworth_lowpass(int order, double cutoff_hz,
                                                         double sample_rate_hz) {
  check_order(order);
  // Bilinear transform with the cutoff prewarped: s' = k (1 - z^-1)/(1 + z^-1).
  const double k = 1.0 / std::tan(kPi * cutoff_hz / sample_rate_hz);
  std::vector<dsp::BiquadCoefficients> out;
  for (const double a : pair_damping(order)) {
    const double d = k * k + a * k + 1.0;
    dsp::BiquadCoefficients c;
    c.b0 = 1.0 / d;
    c.b1 = 2.0 / d;
    c.b2 = 1.0 / d;
    c.a1 = (2.0 - 2.0 * k * k) / d;
    c.a2 = (k * k - a * k + 1.0) / d;
    out.push_back(c);
  }
  return out;
}

std::vector<dsp::BiquadCoefficients> butterworth_highpass(int order, double cutoff_hz,
                                                          double sample_rate_hz) {
  check_order(order);
  // Low-pass to high-pass: s' -> 1/s', which turns the numerator into s'^2.
  const double k = 1.0 / std::tan(kPi * cutoff_hz / sample_rate_hz);
  std::vector<dsp::BiquadCoefficients> out;
  for (const double a : pair_damping(order)) {
    const double d = k * k + a * k + 1.0;
    dsp::BiquadCoefficients c;
    c.b0 = k * k / d;
    c.b1 = -2.0 * k * k / d;
    c.b2 = k * k / d;
    c.a1 = (2.0 - 2.0 * k * k) / d;
    c.a2 = (k * k - a * k + 1.0) / d;
    out.push_back(c);
  }
  return out;
}

BandLimitedNoise::BandLimitedNoise(const StimulusConfig& config)
    : config_(config), rng_(sim::Rng(config.seed).fork(0x5717u)) {
  const double nyquist = 0.5 * config.sample_rate_hz;
  if (!(config.sample_rate_hz > 0.0) || !(config.low_hz > 0.0) ||
      !(config.high_hz > config.low_hz) || !(config.high_hz < nyquist))
    throw Error("stimulus: band " + std::to_string(config.low_hz) + ".." +
                std::to_string(config.high_hz) + " Hz must satisfy 0 < low < high < fs/2");
  if (!(config.rms >= 0.0) || !std::isfinite(config.rms))
    throw Error("stimulus: RMS must be finite and non-negative");
  sections_ = butterworth_highpass(config.order, config.low_hz, config.sample_rate_hz);
  for (const auto& c : butterworth_lowpass(config.order, config.high_hz, config.sample_rate_hz))
    sections_.push_back(c);
  states_.assign(sections_.size(), dsp::BiquadState{});

  // Output variance per unit-variance white input = energy of the impulse
  // response (Parseval). The slowest pole decays to 1e-16 within a few
  // thousand samples; one second is ample for any band this class accepts.
  double energy = 0.0;
  std::vector<dsp::BiquadState> probe(sections_.size());
  const int n = static_cast<int>(config.sample_rate_hz);
  for (int i = 0; i < n; ++i) {
    double x = i == 0 ? 1.0 : 0.0;
    for (std::size_t s = 0; s < sections_.size(); ++s) x = probe[s].process(sections_[s], x);
    energy += x * x;
  }
  input_sigma_ = config.rms / std::sqrt(energy);

  // Run the filter in so that the first samples already have the stationary
  // statistics (no start-up transient in a recording).
  for (int i = 0; i < n / 10; ++i) next();
}

double BandLimitedNoise::next() {
  double x = input_sigma_ * rng_.normal();
  for (std::size_t s = 0; s < sections_.size(); ++s) x = states_[s].process(sections_[s], x);
  return x;
}

void BandLimitedNoise::generate(std::span<double> out) {
  for (double& v : out) v = next();
}

void BandLimitedNoise::generate(std::span<float> out) {
  for (float& v : out) v = static_cast<float>(next());
}

double BandLimitedNoise::shaping_magnitude(double frequency_hz) const {
  const double w = kTwoPi * frequency_hz / config_.sample_rate_hz;
  std::complex<double> h = input_sigma_;
  for (const auto& c : sections_) h *= c.response(w);
  return std::abs(h);
}

}  // namespace metrack::characterization
