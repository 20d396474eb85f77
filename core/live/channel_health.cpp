#include "core/live/channel_health.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/units.h"

namespace metrack::live {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string db_text(double db) {
  char buf[32];
  std::snprintf(buf, sizeof buf, std::isfinite(db) ? "%.0f dB" : "< 0 dB", db);
  return buf;
}
}  // namespace

SpectrumConfig health_spectrum_config(const Rig& rig) {
  SpectrumConfig c = spectrum_config_for(rig);
  c.segment_length = 32768;
  c.average_s = c.max_average_s = 2.0;
  return c;
}

ChannelHealth::ChannelHealth(const Rig& rig, int input_channels, double residual_window_s,
                             double clip_window_s)
    : rig_(rig), channels_(input_channels) {
  for (const auto& s : rig_.sensors)
    for (const auto& e : s.elements) {
      element_channel_.push_back(e.input_channel);
      sensitivity_v_per_t_.push_back(e.sensitivity_v_per_t);
    }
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
  noise_v2_per_hz_.assign(cells, kNaN);
  shunt_snr_db_.assign(shunt_channel_.size(), kNaN);
  residual_.assign(cells * static_cast<std::size_t>(residual_frames_), kNaN);
  weight_.assign(residual_.size(), 0.0);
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
  return rig_.sensors[s].name + "." +
         rig_.sensors[s].elements[static_cast<std::size_t>(element % 3)].axis;
}

std::string ChannelHealth::coil_name(int coil) const {
  const std::size_t a = static_cast<std::size_t>(coil / 3);
  return rig_.actuators[a].name + "." +
         rig_.actuators[a].coils[static_cast<std::size_t>(coil % 3)].axis;
}

void ChannelHealth::push(const FrameResult& r) {
  const std::size_t K = carrier_hz_.size();
  const std::size_t cells = element_channel_.size() * K;
  const std::size_t row = static_cast<std::size_t>(pushed_ % residual_frames_);
  double* res = &residual_[row * cells];
  double* weight = &weight_[row * cells];
  std::fill(res, res + cells, kNaN);
  std::fill(weight, weight + cells, 0.0);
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
        weight[element * K + carrier] = std::norm(at(pr.ratio, i, j));
      }
  }
  const std::size_t crow =
      static_cast<std::size_t>(pushed_ % clip_frames_) * static_cast<std::size_t>(channels_);
  for (int c = 0; c < channels_; ++c) {
    const std::size_t k = static_cast<std::size_t>(c);
    clipped_[crow + k] = k < r.channel_clipped.size() ? r.channel_clipped[k] : 0;
    nonfinite_[crow + k] = k < r.channel_nonfinite.size() ? r.channel_nonfinite[k] : 0;
  }
  ++pushed_;
}

double ChannelHealth::snr_at(const SpectrumMonitor& spectra, int index, double f_hz,
                             double* noise_v2_per_hz) const {
  *noise_v2_per_hz = kNaN;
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
  *noise_v2_per_hz = n0;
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
    for (std::size_t k = 0; k < K; ++k) {
      double& n0 = noise_v2_per_hz_[e * K + k];
      snr_db_[e * K + k] = index < 0 ? (n0 = kNaN) : snr_at(spectra, index, carrier_hz_[k], &n0);
    }
  }
  for (std::size_t j = 0; j < shunt_channel_.size(); ++j) {
    const int index = spectra.index_of(shunt_channel_[j]);
    double n0 = kNaN;
    shunt_snr_db_[j] = index < 0 ? kNaN : snr_at(spectra, index, carrier_hz_[j], &n0);
  }
}

double ChannelHealth::snr_db(int element, int carrier) const {
  return snr_db_[static_cast<std::size_t>(element) * carrier_hz_.size() +
                 static_cast<std::size_t>(carrier)];
}

double ChannelHealth::shunt_snr_db(int coil) const {
  return shunt_snr_db_[static_cast<std::size_t>(coil)];
}

namespace {
// RMS over the rows of a ring, each row weighted (weights == nullptr: all 1).
double rms_deg(const std::vector<double>& ring, const double* weights, std::size_t stride,
               std::size_t offset, int rows) {
  double sum = 0.0, total = 0.0;
  for (int r = 0; r < rows; ++r) {
    const std::size_t i = static_cast<std::size_t>(r) * stride + offset;
    const double v = ring[i];
    if (std::isnan(v)) continue;
    const double w = weights ? weights[i] : 1.0;
    sum += w * v * v;
    total += w;
  }
  return total > 0.0 ? rad_to_deg(std::sqrt(sum / total)) : kNaN;
}
}  // namespace

double ChannelHealth::phase_residual_rms_deg(int element, int carrier) const {
  const std::size_t K = carrier_hz_.size();
  return rms_deg(residual_, weight_.data(), element_channel_.size() * K,
                 static_cast<std::size_t>(element) * K + static_cast<std::size_t>(carrier),
                 residual_frames_);
}

double ChannelHealth::pair_phase_residual_rms_deg(int pair) const {
  return rms_deg(pair_residual_, nullptr, static_cast<std::size_t>(rig_.pair_count()),
                 static_cast<std::size_t>(pair), residual_frames_);
}

double ChannelHealth::noise_t_per_rthz(int element) const {
  const std::size_t K = carrier_hz_.size();
  const auto first =
      noise_v2_per_hz_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(element) * K);
  const double n0 = median(std::vector<double>(first, first + static_cast<std::ptrdiff_t>(K)));
  return std::sqrt(n0) / sensitivity_v_per_t_[static_cast<std::size_t>(element)];
}

ElementStatus ChannelHealth::element_status(int element) const {
  const std::size_t K = carrier_hz_.size();
  const auto best = [&](int e) {
    double b = kNaN;
    for (std::size_t k = 0; k < K; ++k) {
      const double s = snr_db_[static_cast<std::size_t>(e) * K + k];
      if (!std::isnan(s) && !(s <= b)) b = s;  // NaN-aware max; -inf counts
    }
    return b;
  };
  const double mine = best(element);
  if (std::isnan(mine)) {
    // A noise density of exactly zero at every carrier: the input delivers
    // digital silence, which no connected sensor does.
    bool silent = true;
    for (std::size_t k = 0; k < K; ++k)
      silent &= noise_v2_per_hz_[static_cast<std::size_t>(element) * K + k] == 0.0;
    if (silent)
      return {Verdict::kBad, "not connected: input " + std::to_string(element_channel(element)) +
                                 " is digital silence"};
    return {Verdict::kUnknown, "—"};
  }
  // The node's other elements see the same field from other angles.
  const int node = element / 3;
  int strongest = -1;
  double theirs = -std::numeric_limits<double>::infinity();
  for (int e = 3 * node; e < 3 * node + 3; ++e)
    if (e != element && best(e) > theirs) {
      theirs = best(e);
      strongest = e;
    }
  const std::string sibling = strongest >= 0 ? element_name(strongest) + " " + db_text(theirs) : "";
  // A node none of whose elements hears any carrier above the noise: the
  // whole node is unconnected or hears noise only (its noise floor may then
  // be anything, so this comes first).
  if (mine < kNoSignalDb && !(theirs >= kNoSignalDb))
    return {Verdict::kBad, "noise only: " + db_text(mine) + " at best, as every element of its node"};
  // Noise floor against all elements' first: a noisy element also sees little
  // of the carriers, and its noise is the reason.
  std::vector<double> all;
  for (int e = 0; e < element_count(); ++e) all.push_back(noise_t_per_rthz(e));
  const double typical = median(all), noise = noise_t_per_rthz(element);
  if (std::isfinite(typical) && std::isfinite(noise) && typical > 0.0) {
    const double above_db = 20.0 * std::log10(noise / typical);
    char buf[96];
    std::snprintf(buf, sizeof buf, "noise %.0f dB above the other elements'", above_db);
    if (above_db > kNoisyBadDb) return {Verdict::kBad, buf};
    if (above_db > kNoisyWarnDb) return {Verdict::kWarn, buf};
  }
  if (mine < kNoSignalDb && theirs >= kSiblingStrongDb)
    return {Verdict::kBad, "no signal: " + db_text(mine) + " at best, " + sibling};
  if (theirs - mine > kWeakBelowSiblingsDb)
    return {Verdict::kWarn, "weak: " + db_text(mine) + " at best, " + sibling};
  return {Verdict::kOk, "ok"};
}

Verdict ChannelHealth::residual_verdict(double residual_deg, double snr_db, double warn_deg,
                                        double bad_deg) const {
  if (std::isnan(residual_deg) || std::isnan(snr_db)) return Verdict::kUnknown;
  if (!(snr_db >= kResidualMinSnrDb)) return Verdict::kOk;  // mostly noise there
  // The angle noise of a phasor at this SNR: 1/sqrt(2 SNR) rad.
  const double noise_deg = rad_to_deg(1.0 / std::sqrt(2.0 * std::pow(10.0, snr_db / 10.0)));
  const double beyond = residual_deg / kResidualNoiseFactor;
  if (residual_deg > bad_deg && beyond > noise_deg) return Verdict::kBad;
  if (residual_deg > warn_deg && beyond > noise_deg) return Verdict::kWarn;
  return Verdict::kOk;
}

Verdict ChannelHealth::phase_verdict(int element, int carrier) const {
  return residual_verdict(phase_residual_rms_deg(element, carrier), snr_db(element, carrier),
                          kEntryResidualBadDeg, kEntryResidualBadDeg);
}

Verdict ChannelHealth::pair_phase_verdict(int pair) const {
  // The pair's figure is |z|^2-weighted: its strongest entries set its noise.
  const int S = static_cast<int>(rig_.sensors.size());
  const int a = pair / S, s = pair % S;
  double best = kNaN;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double v = snr_db(3 * s + i, rig_.coil_index(a, j));
      if (!std::isnan(v) && !(v <= best)) best = v;
    }
  return residual_verdict(pair_phase_residual_rms_deg(pair), best, kResidualWarnDeg,
                          kResidualBadDeg);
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
    n += nonfinite_[static_cast<std::size_t>(r) * channels_ + static_cast<std::size_t>(channel)] !=
         0;
  return n;
}

}  // namespace metrack::live
