#include "core/live/spectrum_monitor.h"

#include <algorithm>
#include <cmath>
#include <span>

#include "core/error.h"

namespace metrack::live {

SpectrumConfig spectrum_config_for(const Rig& rig) {
  SpectrumConfig c;
  c.sample_rate_hz = rig.sample_rate_hz;
  c.input_full_scale_v = rig.input_full_scale_v;
  return c;
}

SpectrumMonitor::SpectrumMonitor(SpectrumConfig config) : config_(config) {
  if (!(config_.sample_rate_hz > 0.0)) throw Error("spectrum: sample rate must be positive");
  if (config_.segment_length < 16) throw Error("spectrum: segment shorter than 16 samples");
  if (!(config_.band_hi_hz > config_.band_lo_hz)) throw Error("spectrum: empty frequency band");
  const double segment_s = static_cast<double>(config_.segment_length) / config_.sample_rate_hz;
  config_.max_average_s = std::max(config_.max_average_s, segment_s);
  capacity_ = static_cast<std::size_t>(std::ceil(config_.max_average_s * config_.sample_rate_hz));
  set_average_s(config_.average_s);
  const double bin = bin_hz();
  first_bin_ = static_cast<std::size_t>(std::ceil(config_.band_lo_hz / bin));
  const std::size_t last = std::min(static_cast<std::size_t>(std::floor(config_.band_hi_hz / bin)),
                                    config_.segment_length / 2);
  for (std::size_t k = first_bin_; k <= last; ++k)
    frequency_hz_.push_back(bin * static_cast<double>(k));
  // One estimator for every channel and update: its window and FFT plan are
  // made once (making them per channel per update took ~10 % of the studio's
  // GUI thread).
  dsp::WelchConfig wc;
  wc.sample_rate_hz = config_.sample_rate_hz;
  wc.segment_s = segment_s;
  wc.overlap = config_.overlap;
  wc.window = config_.window;
  welch_ = std::make_unique<dsp::Welch>(wc, 1);
}

double SpectrumMonitor::bin_hz() const {
  return config_.sample_rate_hz / static_cast<double>(config_.segment_length);
}

void SpectrumMonitor::set_channels(std::vector<int> channels) {
  channels_ = std::move(channels);
  ring_.assign(channels_.size(), std::vector<double>(capacity_, 0.0));
  asd_.assign(channels_.size(), std::vector<double>(frequency_hz_.size(), 0.0));
  psd_ = asd_;
  clear();
}

void SpectrumMonitor::set_average_s(double seconds) {
  const double segment_s = static_cast<double>(config_.segment_length) / config_.sample_rate_hz;
  config_.average_s =
      std::clamp(std::isfinite(seconds) ? seconds : segment_s, segment_s, config_.max_average_s);
}

void SpectrumMonitor::clear() {
  write_ = filled_ = 0;
  segments_ = 0;
  for (auto& a : asd_) std::fill(a.begin(), a.end(), 0.0);
  for (auto& p : psd_) std::fill(p.begin(), p.end(), 0.0);
}

double SpectrumMonitor::buffered_s() const {
  return static_cast<double>(filled_) / config_.sample_rate_hz;
}

int SpectrumMonitor::index_of(int input_channel) const {
  const auto it = std::find(channels_.begin(), channels_.end(), input_channel);
  return it == channels_.end() ? -1 : static_cast<int>(it - channels_.begin());
}

void SpectrumMonitor::push(const float* in, int frames, int channels) {
  if (channels_.empty() || frames <= 0) return;
  const double scale = config_.input_full_scale_v;
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const int ch = channels_[c];
    if (ch < 0 || ch >= channels) continue;
    auto& ring = ring_[c];
    std::size_t w = write_;
    for (int i = 0; i < frames; ++i) {
      const float s = in[static_cast<std::size_t>(i) * static_cast<std::size_t>(channels) +
                         static_cast<std::size_t>(ch)];
      ring[w] = std::isfinite(s) ? scale * s : 0.0;
      if (++w == capacity_) w = 0;
    }
  }
  write_ = (write_ + static_cast<std::size_t>(frames)) % capacity_;
  filled_ = std::min(capacity_, filled_ + static_cast<std::size_t>(frames));
}

bool SpectrumMonitor::compute() {
  const std::size_t want =
      static_cast<std::size_t>(std::llround(config_.average_s * config_.sample_rate_hz));
  const std::size_t n = std::min(filled_, std::max(want, config_.segment_length));
  if (channels_.empty() || n < config_.segment_length) return false;
  // The newest n samples of the ring, oldest first: up to two contiguous runs.
  const std::size_t start = (write_ + capacity_ - n) % capacity_;
  const std::size_t first_run = std::min(n, capacity_ - start);
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    dsp::Welch& welch = *welch_;
    welch.reset();
    const auto& ring = ring_[c];
    welch.push(std::span<const double>(ring.data() + start, first_run));
    if (first_run < n) welch.push(std::span<const double>(ring.data(), n - first_run));
    const std::vector<double> psd = welch.psd();
    for (std::size_t k = 0; k < frequency_hz_.size(); ++k) {
      psd_[c][k] = psd[first_bin_ + k];
      asd_[c][k] = std::sqrt(psd_[c][k]);
    }
    segments_ = welch.segments();
  }
  return true;
}

}  // namespace metrack::live
