#include "io/live/channel_health.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/units.h"

namespace metrack::io {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

ChannelHealth::ChannelHealth(const Rig& rig, int input_channels, double residual_window_s,
                             double clip_window_s)
    : rig_(rig), channels_(input_channels) {
  for (const auto& s : rig_.sensors)
    for (const auto& e : s.elements) element_channel_.push_back(e.input_channel);
  for (const auto& a : rig_.actuators)
    for (const auto& c : a.coils) {
      shunt_channel_.push_back(c.current_channel);
      carrier_hz_.push_back(c.frequency_hz);
    }
  const double frame_rate = rig_.sample_rate_hz / rig_.frame_size;
  residual_frames_ = std::max(1, static_cast<int>(std::lround(residual_window_s * frame_rate)));
  clip_frames_ = std::max(1, static_cast<int>(std::lround(clip_window_s * frame_rate)));
  clear();
}

void ChannelHealth::clear() {
  const std::size_t cells = element_channel_.size() * carrier_hz_.size();
  snr_db_.assign(cells, kNaN);
  shunt_snr_db_.assign(shunt_channel_.size(), kNaN);
  residual_.assign(cells * static_cast<std::size_t>(residual_frames_), kNaN);
  pair_residual_.assign(static_cast<std::size_t>(rig_.pair_count()) * residual_frames_, kNaN);
  clipped_.assign(static_cast<std::size_t>(channels_) * clip_frames_, 0);
  nonfinite_.assign(clipped_.size(), 0);
  pushed_ = 0;
}

std::vector<int> ChannelHealth::monitored_channels() const {
  std::vector<int> c = element_channel_;
  c.insert(c.end(), shunt_channel_.begin(), shunt_channel_.end());
  return c;
}

std::string ChannelHealth::element_name(int element) const {
  const std::size_t s = static_cast<std::size_t>(element / 3);
  return rig_.sensors[s].name + "." + rig_.sensors[s].elements[static_cast<std::size_t>(element % 3)].axis;
}

std::string ChannelHealth::coil_name(int coil) const {
  const std::size_t a = static_cast<std::size_t>(coil / 3);
  return rig_.actuators[a].name + "." + rig_.actuators[a].coils[static_cast<std::size_t>(coil % 3)].axis;
}

void ChannelHealth::push(const FrameResult& r) {
  const std::size_t K = carrier_hz_.size();
  const std::size_t cells = element_channel_.size() * K;
  const std::size_t row = static_cast<std::size_t>(pushed_ % residual_frames_);
  double* res = &residual_[row * cells];
  std::fill(res, res + cells, kNaN);
  double* pres = &pair_residual_[row * static_cast<std::size_t>(rig_.pair_count())];
  const int S = static_cast<int>(rig_.sensors.size());
  for (int p = 0; p < static_cast<int>(r.pairs.size()) && p < rig_.pair_count(); ++p) {
    const PairResult& pr = r.pairs[static_cast<std::size_t>(p)];
    pres[p] = pr.valid ? pr.field.phase_residual_rms_rad : kNaN;
    if (!pr.valid) continue;
    const int a = p / S, s = p % S;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const std::size_t element = static_cast<std::size_t>(3 * s + i);
        const std::size_t carrier = static_cast<std::size_t>(rig_.coil_index(a, j));
        res[element * K + carrier] = pr.field.phase_residual_rad(i, j);
      }
  }
  const std::size_t crow = static_cast<std::size_t>(pushed_ % clip_frames_) * static_cast<std::size_t>(channels_);
  for (int c = 0; c < channels_; ++c) {
    const std::size_t k = static_cast<std::size_t>(c);
    clipped_[crow + k] = k < r.channel_clipped.size() ? r.channel_clipped[k] : 0;
    nonfinite_[crow + k] = k < r.channel_nonfinite.size() ? r.channel_nonfinite[k] : 0;
  }
  ++pushed_;
}

double ChannelHealth::snr_at(const SpectrumMonitor& spectra, int index, double f_hz) const {
  const auto& f = spectra.frequency_hz();
  const auto& psd = spectra.psd_v2_per_hz(index);
  if (f.empty() || spectra.segments() == 0) return kNaN;
  double spacing = std::numeric_limits<double>::infinity();
  for (const double c : carrier_hz_)
    if (std::abs(c - f_hz) > 0.0) spacing = std::min(spacing, std::abs(c - f_hz));
  const double half_span = std::isfinite(spacing) ? spacing / 2.0 : 25.0;
  const double bin = spectra.bin_hz();
  double signal = 0.0;
  int signal_bins = 0;
  std::vector<double> noise;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double d = std::abs(f[k] - f_hz);
    if (d <= kSignalHalfWidthHz) {
      signal += psd[k] * bin;
      ++signal_bins;
      continue;
    }
    if (d > half_span) continue;
    bool near_carrier = false;
    for (const double c : carrier_hz_) near_carrier |= std::abs(f[k] - c) < kGuardHz;
    if (!near_carrier) noise.push_back(psd[k]);
  }
  if (noise.empty() || signal_bins == 0) return kNaN;
  auto mid = noise.begin() + static_cast<std::ptrdiff_t>(noise.size() / 2);
  std::nth_element(noise.begin(), mid, noise.end());
  const double n0 = *mid;  // V^2/Hz
  const double net = signal - n0 * bin * signal_bins;
  const double bandwidth_hz = rig_.sample_rate_hz / rig_.matched_filter_length;
  if (!(n0 > 0.0)) return kNaN;
  if (!(net > 0.0)) return -std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(net / (n0 * bandwidth_hz));
}

void ChannelHealth::update_snr(const SpectrumMonitor& spectra) {
  const std::size_t K = carrier_hz_.size();
  for (std::size_t e = 0; e < element_channel_.size(); ++e) {
    const int index = spectra.index_of(element_channel_[e]);
    for (std::size_t k = 0; k < K; ++k)
      snr_db_[e * K + k] = index < 0 ? kNaN : snr_at(spectra, index, carrier_hz_[k]);
  }
  for (std::size_t j = 0; j < shunt_channel_.size(); ++j) {
    const int index = spectra.index_of(shunt_channel_[j]);
    shunt_snr_db_[j] = index < 0 ? kNaN : snr_at(spectra, index, carrier_hz_[j]);
  }
}

double ChannelHealth::snr_db(int element, int carrier) const {
  return snr_db_[static_cast<std::size_t>(element) * carrier_hz_.size() + static_cast<std::size_t>(carrier)];
}

double ChannelHealth::shunt_snr_db(int coil) const { return shunt_snr_db_[static_cast<std::size_t>(coil)]; }

namespace {
double rms_deg(const std::vector<double>& ring, std::size_t stride, std::size_t offset, int rows) {
  double sum = 0.0;
  int n = 0;
  for (int r = 0; r < rows; ++r) {
    const double v = ring[static_cast<std::size_t>(r) * stride + offset];
    if (std::isnan(v)) continue;
    sum += v * v;
    ++n;
  }
  return n == 0 ? kNaN : rad_to_deg(std::sqrt(sum / n));
}
}  // namespace

double ChannelHealth::phase_residual_rms_deg(int element, int carrier) const {
  const std::size_t K = carrier_hz_.size();
  return rms_deg(residual_, element_channel_.size() * K,
                 static_cast<std::size_t>(element) * K + static_cast<std::size_t>(carrier), residual_frames_);
}

double ChannelHealth::pair_phase_residual_rms_deg(int pair) const {
  return rms_deg(pair_residual_, static_cast<std::size_t>(rig_.pair_count()), static_cast<std::size_t>(pair),
                 residual_frames_);
}

int ChannelHealth::clipped_frames(int channel) const {
  int n = 0;
  for (int r = 0; r < clip_frames_; ++r)
    n += clipped_[static_cast<std::size_t>(r) * channels_ + static_cast<std::size_t>(channel)] != 0;
  return n;
}

int ChannelHealth::nonfinite_frames(int channel) const {
  int n = 0;
  for (int r = 0; r < clip_frames_; ++r)
    n += nonfinite_[static_cast<std::size_t>(r) * channels_ + static_cast<std::size_t>(channel)] != 0;
  return n;
}

}  // namespace metrack::io
