#include "core/pipeline.h"

#include <cmath>
#include <limits>

#include "core/estimator/pose_fit.h"
#include "core/dsp/resonator.h"
#include "core/dsp/sensor_model.h"
#include "core/error.h"
#include "core/frame_time.h"

namespace metrack {

namespace {
// After a NaN or a clipped sample the equalizer's output is wrong for about its
// impulse response (the cut filter's poles are ~V0 * fb wide: well under 10 ms).
constexpr SampleIndex kEqualizerSettleSamples = 480;  // 10 ms at 48 kHz
constexpr int kPhaseUpdateEvery = 8;
constexpr SampleIndex kNever = std::numeric_limits<SampleIndex>::min() / 2;
// The noise floor's running mean settles over this many frames (~0.7 s at
// 93.75 Hz), then follows slow changes with the same time constant.
constexpr long kNoiseFrames = 64;
// How many times its noise energy a row or column of the field matrix may
// fall short of a dipole's least share (see check_signal).
constexpr double kNoiseAllowance = 3.0;

// Two noise probes, two frequency bins (2 fs / L) below the lowest and above
// the highest carrier: a whole number of cycles away from every carrier that
// is itself a whole number of cycles in the window (validate_rig warns about
// any other), so a steady carrier leaks nothing into them, and close enough
// that the equalized noise there is the noise at the carriers. A probe that
// would leave (0, fs/2) is dropped.
std::vector<double> noise_probes_hz(const Rig& rig) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& a : rig.actuators)
    for (const auto& c : a.coils) {
      lo = std::min(lo, c.frequency_hz);
      hi = std::max(hi, c.frequency_hz);
    }
  const double step_hz = 2.0 * rig.sample_rate_hz / rig.matched_filter_length;
  std::vector<double> probes;
  if (lo - step_hz > 0.0) probes.push_back(lo - step_hz);
  if (hi + step_hz < 0.5 * rig.sample_rate_hz) probes.push_back(hi + step_hz);
  return probes;
}
// Equalizer, transposed direct form II, across elements: the element loop is
// the inner one so it vectorizes, and with NE known at compile time the filter
// states stay in registers for the whole frame (the recursion over samples is
// latency-bound; NE independent lanes hide that latency).
// Returns the largest |input| seen (NaN if any input was NaN or Inf): the
// check rides along in a loop that is latency-bound anyway.
template <int NE, typename T>
double equalize_fixed(const T* src, std::size_t stride, double scale, int frame, const double* b0,
                      const double* b1, const double* b2, const double* a1, const double* a2,
                      double* s1_io, double* s2_io, double* out) {
  double s1[NE], s2[NE], c0[NE], c1[NE], c2[NE], d1[NE], d2[NE], peak[NE], bad[NE];
  for (int e = 0; e < NE; ++e) {
    s1[e] = s1_io[e];
    s2[e] = s2_io[e];
    c0[e] = b0[e] * scale;  // input scaling folded into the feed-forward part
    c1[e] = b1[e] * scale;
    c2[e] = b2[e] * scale;
    d1[e] = a1[e];
    d2[e] = a2[e];
    peak[e] = 0.0;
    bad[e] = 0.0;
  }
  for (int n = 0; n < frame; ++n) {
    const T* x = src + static_cast<std::size_t>(n) * stride;
    double* y = out + static_cast<std::size_t>(n) * NE;
#pragma omp simd
    for (int e = 0; e < NE; ++e) {
      const double xv = static_cast<double>(x[e]);
      const double ax = xv < 0 ? -xv : xv;
      peak[e] = ax > peak[e] ? ax : peak[e];
      bad[e] += xv - xv;  // 0 for finite input, NaN for NaN or Inf
      const double yv = c0[e] * xv + s1[e];
      s1[e] = c1[e] * xv - d1[e] * yv + s2[e];
      s2[e] = c2[e] * xv - d2[e] * yv;
      y[e] = yv;
    }
  }
  double worst = 0.0, nonfinite = 0.0;
  for (int e = 0; e < NE; ++e) {
    s1_io[e] = s1[e];
    s2_io[e] = s2[e];
    worst = peak[e] > worst ? peak[e] : worst;
    nonfinite += bad[e];
  }
  return std::isnan(nonfinite) ? std::numeric_limits<double>::quiet_NaN() : worst;
}

}  // namespace

const char* to_string(PhaseSource s) {
  switch (s) {
    case PhaseSource::kCalibration:
      return "calibration";
    case PhaseSource::kRig:
      return "rig";
    case PhaseSource::kData:
      return "data";
  }
  return "?";
}

const char* to_string(InvalidReason r) {
  switch (r) {
    case InvalidReason::kNone:
      return "valid";
    case InvalidReason::kWindowFilling:
      return "window filling";
    case InvalidReason::kNonFinite:
      return "NaN or Inf input";
    case InvalidReason::kClipping:
      return "clipping";
    case InvalidReason::kCoilSilent:
      return "coil silent";
    case InvalidReason::kNoSignal:
      return "no signal";
    case InvalidReason::kNoiseOnly:
      return "no signal above noise";
    case InvalidReason::kNotDipole:
      return "not a dipole field";
    case InvalidReason::kOutOfRange:
      return "out of range";
  }
  return "?";
}

std::optional<Eigen::Matrix3d> rig_phases(const Rig& rig, int actuator, int sensor) {
  Eigen::Matrix3d phi;
  const auto& node = rig.sensors.at(sensor);
  for (int i = 0; i < 3; ++i) {
    const auto& p = node.elements.at(i).carrier_phase_rad;
    if (!p) return std::nullopt;
    for (int j = 0; j < 3; ++j) phi(i, j) = p->at(rig.coil_index(actuator, j));
  }
  return phi;
}

Eigen::Matrix3d pair_scale(const Rig& rig, int a, int s) {
  Eigen::Matrix3d scale;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      scale(i, j) = kTwoPi / (kMu0 * rig.actuators.at(a).coils.at(j).moment_per_ampere_m2 *
                              rig.sensors.at(s).elements.at(i).sensitivity_v_per_t);
  return scale;
}

Eigen::Matrix3d pair_phase_prior(const Rig& rig, int a, int s) {
  Eigen::Matrix3d prior;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      prior(i, j) = dsp::mechanical_residual_phase_rad(
          dsp::SensorResponse::of(rig.sensors.at(s).elements.at(i), rig.sample_rate_hz),
          rig.actuators.at(a).coils.at(j).frequency_hz);
  return prior;
}

FramePipeline::FramePipeline(const Rig& rig, PipelineOptions options)
    : rig_(rig),
      options_(std::move(options)),
      element_count_(0),
      coil_count_(rig.coil_count()),
      carrier_count_(rig.coil_count()),
      bank_([&] {
        std::vector<double> carriers;
        for (const auto& a : rig.actuators)
          for (const auto& c : a.coils) carriers.push_back(c.frequency_hz);
        int elements = 0;
        for (const auto& s : rig.sensors) elements += static_cast<int>(s.elements.size());
        std::vector<int> shunt_carrier(carriers.size());
        for (std::size_t k = 0; k < carriers.size(); ++k) shunt_carrier[k] = static_cast<int>(k);
        for (double f : noise_probes_hz(rig)) carriers.push_back(f);
        return dsp::MatchedFilterBank(rig.matched_filter_length, rig.frame_size, rig.sample_rate_hz,
                                      carriers, elements, shunt_carrier, options_.amplitude_slopes);
      }()) {
  if (options_.first_sample < 0) throw Error("pipeline: first_sample must not be negative");
  next_start_ = options_.first_sample;
  const int n_in = options_.input_channel_count;
  for (const auto& a : rig_.actuators)
    for (const auto& c : a.coils) {
      carriers_hz_.push_back(c.frequency_hz);
      shunt_channel_.push_back(c.current_channel);
    }
  for (const auto& s : rig_.sensors)
    for (const auto& e : s.elements) {
      element_channel_.push_back(e.input_channel);
      const auto q = dsp::equalizer(dsp::SensorResponse::of(e, rig_.sample_rate_hz));
      b0_.push_back(q.b0);
      b1_.push_back(q.b1);
      b2_.push_back(q.b2);
      a1_.push_back(q.a1);
      a2_.push_back(q.a2);
    }
  element_count_ = static_cast<int>(element_channel_.size());
  probe_count_ = static_cast<int>(noise_probes_hz(rig_).size());
  noise_power_v2_.assign(element_count_, 0.0);
  elements_contiguous_ = true;
  for (int e = 1; e < element_count_; ++e)
    elements_contiguous_ &= element_channel_[e] == element_channel_[0] + e;
  s1_.assign(element_count_, 0.0);
  s2_.assign(element_count_, 0.0);
  s1_saved_ = s1_;
  s2_saved_ = s2_;
  raw_elements_.resize(rig_.frame_size, element_count_);
  equalized_.resize(rig_.frame_size, element_count_);
  currents_.resize(rig_.frame_size, coil_count_);
  last_bad_nonfinite_.assign(n_in, kNever);
  last_bad_clip_.assign(n_in, kNever);

  const int n_pairs = rig_.pair_count();
  options_.calibration.resize(n_pairs);
  options_.data_phases_rad.resize(n_pairs);
  estimators_.resize(n_pairs);
  int element_base = 0;
  std::vector<int> sensor_base;
  for (const auto& s : rig_.sensors) {
    sensor_base.push_back(element_base);
    element_base += static_cast<int>(s.elements.size());
  }
  for (int a = 0; a < static_cast<int>(rig_.actuators.size()); ++a) {
    for (int s = 0; s < static_cast<int>(rig_.sensors.size()); ++s) {
      PairSetup p;
      p.actuator = a;
      p.sensor = s;
      const auto& node = rig_.sensors[s];
      const auto& act = rig_.actuators[a];
      for (int i = 0; i < 3; ++i) {
        p.element_slot[i] = sensor_base[s] + i;
        p.channels[i] = node.elements[i].input_channel;
      }
      for (int j = 0; j < 3; ++j) {
        p.coil_slot[j] = rig_.coil_index(a, j);
        p.carrier_slot[j] = rig_.coil_index(a, j);
        p.channels[3 + j] = act.coils[j].current_channel;
      }
      p.scale = pair_scale(rig_, a, s);
      p.noise_shape = estimator::entry_noise_shape(rig_, a, s, noise_probes_hz(rig_));
      p.prior_rad = pair_phase_prior(rig_, a, s);
      const int index = static_cast<int>(pairs_.size());
      const auto& cal = options_.calibration[index];
      const auto rig_phi = rig_phases(rig_, a, s);
      if (cal) {
        p.source = PhaseSource::kCalibration;
        p.phase_rad = cal->phase_rad;
        p.weights = cal->weights;
        // A calibration's own phases are known up to a sign per entry: its pose map is for
        // the field of the rig's absolute phases (docs/dev/architecture.md#pose-calibration).
        if (cal->pose_map && rig_phi) {
          p.pose_absolute = true;
          p.pose_rotation = phase_rotation(*rig_phi);
          p.pose_map = cal->pose_map;
        }
      } else if (rig_phi) {
        p.source = PhaseSource::kRig;
        p.phase_rad = *rig_phi;
        p.pose_absolute = true;
        p.pose_rotation = phase_rotation(*rig_phi);
      } else if (const auto& d = options_.data_phases_rad[index]) {
        p.source = PhaseSource::kData;
        p.phase_rad = *d;
      } else {
        p.source = PhaseSource::kData;
        p.phase_rad = p.prior_rad;
        p.learning = true;
      }
      p.rotation = phase_rotation(p.phase_rad);
      pairs_.push_back(p);
    }
  }
}

FrameResult FramePipeline::make_result() const {
  FrameResult r;
  r.pairs.resize(pairs_.size());
  r.coil_current_a.resize(coil_count_);
  r.element_phasor_v.resize(static_cast<std::size_t>(element_count_) * carrier_count_);
  r.channel_clipped.resize(options_.input_channel_count);
  r.channel_nonfinite.resize(options_.input_channel_count);
  r.element_noise_v.resize(element_count_);
  return r;
}

template <typename Sample>
void FramePipeline::ingest(const Sample* in, FrameResult& out) {
  const int n_in = options_.input_channel_count;
  const int frame = rig_.frame_size;
  const int ne = element_count_;
  const double fs_v = rig_.input_full_scale_v;
  const double amps_per_unit = fs_v / rig_.shunt_ohm;
  const double clip = options_.clip_level;
  std::fill(out.channel_clipped.begin(), out.channel_clipped.end(), 0);
  std::fill(out.channel_nonfinite.begin(), out.channel_nonfinite.end(), 0);
  const double *b0 = b0_.data(), *b1 = b1_.data(), *b2 = b2_.data(), *a1 = a1_.data(),
               *a2 = a2_.data();

  // Shunts (not equalized), channel-major for the matched filters; the peak
  // check comes for free.
  double shunt_peak = 0.0, shunt_bad = 0.0;
  for (int c = 0; c < coil_count_; ++c) {
    const Sample* src = in + shunt_channel_[c];
    double* dst = currents_.col(c).data();
    double peak = 0.0, bad = 0.0;
#pragma omp simd reduction(max : peak) reduction(+ : bad)
    for (int n = 0; n < frame; ++n) {
      const double x = static_cast<double>(src[static_cast<std::size_t>(n) * n_in]);
      const double ax = x < 0 ? -x : x;
      peak = ax > peak ? ax : peak;
      bad += x - x;  // 0 for finite input, NaN otherwise
      dst[n] = x * amps_per_unit;
    }
    shunt_peak = std::max(shunt_peak, peak);
    shunt_bad += bad;
  }

  // Optimistic path for the usual wiring (12 elements on consecutive inputs):
  // equalize straight from the interleaved frame. Almost every frame is clean;
  // one that is not is redone below from the saved filter state.
  if (ne == 12 && elements_contiguous_ && shunt_peak < clip && !std::isnan(shunt_bad)) {
    std::copy(s1_.begin(), s1_.end(), s1_saved_.begin());
    std::copy(s2_.begin(), s2_.end(), s2_saved_.begin());
    const double peak =
        equalize_fixed<12>(in + element_channel_[0], static_cast<std::size_t>(n_in), fs_v, frame,
                           b0, b1, b2, a1, a2, s1_.data(), s2_.data(), equalized_.data());
    if (peak < clip) {  // false for NaN too
      bank_.push_frame(equalized_, currents_, next_start_);
      next_start_ += frame;
      return;
    }
    std::copy(s1_saved_.begin(), s1_saved_.end(), s1_.begin());
    std::copy(s2_saved_.begin(), s2_saved_.end(), s2_.begin());
  }

  // General path: gather every used channel, flag and neutralize bad samples.
  auto take = [&](int n, int ch) -> double {
    const double x = static_cast<double>(in[static_cast<std::size_t>(n) * n_in + ch]);
    if (!std::isfinite(x)) {
      out.channel_nonfinite[ch] = 1;
      last_bad_nonfinite_[ch] = next_start_ + n;
      return 0.0;  // keeps the filter state finite
    }
    if (std::abs(x) >= clip) {
      out.channel_clipped[ch] = 1;
      last_bad_clip_[ch] = next_start_ + n;
    }
    return x;
  };
  for (int n = 0; n < frame; ++n) {
    double* row = raw_elements_.row(n).data();
    for (int e = 0; e < ne; ++e) row[e] = take(n, element_channel_[e]) * fs_v;
    for (int c = 0; c < coil_count_; ++c)
      currents_(n, c) = take(n, shunt_channel_[c]) * amps_per_unit;
  }
  if (ne == 12) {
    equalize_fixed<12>(raw_elements_.data(), 12, 1.0, frame, b0, b1, b2, a1, a2, s1_.data(),
                       s2_.data(), equalized_.data());
  } else {
    double* s1 = s1_.data();
    double* s2 = s2_.data();
    for (int n = 0; n < frame; ++n) {
      const double* x = raw_elements_.row(n).data();
      double* y = equalized_.row(n).data();
#pragma omp simd
      for (int e = 0; e < ne; ++e) {
        const double yv = b0[e] * x[e] + s1[e];
        s1[e] = b1[e] * x[e] - a1[e] * yv + s2[e];
        s2[e] = b2[e] * x[e] - a2[e] * yv;
        y[e] = yv;
      }
    }
  }
  bank_.push_frame(equalized_, currents_, next_start_);
  next_start_ += frame;
}

void FramePipeline::process_frame(const float* interleaved, FrameResult& out) {
  ingest(interleaved, out);
  evaluate(out);
}

void FramePipeline::process_frame(const double* interleaved, FrameResult& out) {
  ingest(interleaved, out);
  evaluate(out);
}

void FramePipeline::evaluate(FrameResult& out) {
  const int L = rig_.matched_filter_length;
  out.end = next_start_;
  out.time_s = window_time_s(next_start_, L, rig_.sample_rate_hz);
  out.window_full = bank_.window_full();
  if (!out.window_full) {
    for (auto& p : out.pairs) {
      p.valid = false;
      p.reason = InvalidReason::kWindowFilling;
    }
    return;
  }
  for (int c = 0; c < coil_count_; ++c) out.coil_current_a[c] = bank_.shunt_phasor(c);
  for (int e = 0; e < element_count_; ++e)
    for (int k = 0; k < carrier_count_; ++k)
      out.element_phasor_v[static_cast<std::size_t>(e) * carrier_count_ + k] =
          bank_.element_phasor(e, k);

  const SampleIndex affected_from = next_start_ - L - kEqualizerSettleSamples;
  update_noise_floor();
  for (int e = 0; e < element_count_; ++e) out.element_noise_v[e] = std::sqrt(noise_power_v2_[e]);
  for (std::size_t index = 0; index < pairs_.size(); ++index) {
    PairSetup& p = pairs_[index];
    PairResult& r = out.pairs[index];
    r.phase_source = p.source;
    r.valid = false;
    r.reason = InvalidReason::kNone;
    r.reason_channel = -1;
    r.snr_db = std::numeric_limits<double>::quiet_NaN();
    for (int ch : p.channels) {
      if (last_bad_nonfinite_[ch] >= affected_from) {
        r.reason = InvalidReason::kNonFinite;
        r.reason_channel = ch;
        break;
      }
      if (last_bad_clip_[ch] >= affected_from) {
        r.reason = InvalidReason::kClipping;
        r.reason_channel = ch;
        break;
      }
    }
    std::complex<double> current[3], inverse[3];
    for (int j = 0; j < 3; ++j) {
      current[j] = bank_.shunt_phasor(p.coil_slot[j]);
      inverse[j] = std::conj(current[j]) / std::norm(current[j]);
      if (r.reason == InvalidReason::kNone && std::abs(current[j]) < kMinCoilCurrentA) {
        r.reason = InvalidReason::kCoilSilent;
        r.reason_channel = p.coil_slot[j];
      }
    }
    if (r.reason != InvalidReason::kNone) {
      r.distance_m = r.distance_uncalibrated_m = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        at(r.ratio, i, j) = bank_.element_phasor(p.element_slot[i], p.carrier_slot[j]) * inverse[j];
    if (bank_.amplitude_slopes())
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          at(r.ratio_fit, i, j) =
              bank_.element_fit_phasor(p.element_slot[i], p.carrier_slot[j]) * inverse[j];

    const double unsigned_norm = field_norm_unsigned(r.ratio, p.scale);
    const double unsigned_distance = distance_from_norm(unsigned_norm);
    if (!std::isfinite(unsigned_distance)) {
      r.reason = InvalidReason::kNoSignal;
      r.distance_m = r.distance_uncalibrated_m = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    r.reason = check_signal(p, r.ratio, current, unsigned_distance, r);
    if (r.reason != InvalidReason::kNone) {
      r.distance_m = r.distance_uncalibrated_m = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    if (p.learning && unsigned_distance <= options_.strong_signal_range_m) {
      PhaseEstimator& est = estimators_[index];
      est.add(r.ratio);
      // Re-derive phi every few strong frames: it moves slowly, and the
      // arctangents cost more than the rest of the pair.
      if (est.frames() % kPhaseUpdateEvery == 1 || est.frames() < kPhaseUpdateEvery) {
        p.phase_rad = est.estimate(p.prior_rad);
        p.rotation = phase_rotation(p.phase_rad);
      }
      if (options_.phase_learning_frames > 0 && est.frames() >= options_.phase_learning_frames) {
        p.learning = false;  // hold from now on, at the estimate over the whole window
        p.phase_rad = est.estimate(p.prior_rad);
        p.rotation = phase_rotation(p.phase_rad);
      }
    }
    r.phase_settled = !p.learning;
    set_estimates(p, r.ratio, unsigned_distance, r);
  }
}

void FramePipeline::update_noise_floor() {
  if (probe_count_ == 0) return;
  const SampleIndex affected_from = next_start_ - rig_.matched_filter_length - kEqualizerSettleSamples;
  noise_frames_ = std::min(noise_frames_ + 1, kNoiseFrames);
  const double weight = 1.0 / static_cast<double>(noise_frames_);
  for (int e = 0; e < element_count_; ++e) {
    const int ch = element_channel_[e];
    // A NaN or clipped window says nothing about the noise (and would stay in
    // the mean for seconds).
    if (last_bad_nonfinite_[ch] >= affected_from || last_bad_clip_[ch] >= affected_from) continue;
    double power = 0.0;
    for (int q = 0; q < probe_count_; ++q) power += std::norm(bank_.element_phasor(e, carrier_count_ + q));
    noise_power_v2_[e] += weight * (power / probe_count_ - noise_power_v2_[e]);
  }
}

InvalidReason FramePipeline::check_signal(const PairSetup& p, const PairRatios& z,
                                          const std::complex<double>* current, double distance_m,
                                          PairResult& r) const {
  // Energies in 1/m^6 (|theta|^2) of each row (element) and column (coil),
  // and of the noise the probes measured there.
  double row_s[3] = {0, 0, 0}, row_n[3] = {0, 0, 0}, col_s[3] = {0, 0, 0}, col_n[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    const double noise = noise_power_v2_[p.element_slot[i]];
    for (int j = 0; j < 3; ++j) {
      const double w = p.scale(i, j) * p.scale(i, j);
      const double s = std::norm(at(z, i, j)) * w;
      const double n = noise * w / std::norm(current[j]);
      row_s[i] += s;
      row_n[i] += n;
      col_s[j] += s;
      col_n[j] += n;
    }
  }
  // The whole matrix against its noise first: a pair that hears nothing but
  // noise has rows and columns of any shares.
  const double total = row_s[0] + row_s[1] + row_s[2];
  const double noise = row_n[0] + row_n[1] + row_n[2];
  r.snr_db = noise > 0.0 ? 10.0 * std::log10(total / noise)
                         : (total > 0.0 ? std::numeric_limits<double>::infinity()
                                        : -std::numeric_limits<double>::infinity());
  if (!(r.snr_db >= options_.min_snr_db)) {
    // Name the element whose noise weighs most (a noise-only input).
    int loudest = 0;
    for (int k = 1; k < 3; ++k)
      if (row_n[k] > row_n[loudest]) loudest = k;
    if (row_n[loudest] > 0.0) r.reason_channel = p.channels[loudest];
    return InvalidReason::kNoiseOnly;
  }
  // Then the dipole's structure: every element and every coil carries at
  // least 1/6 of the energy (over the tolerance). A dead, unconnected or
  // noise-only element, or a coil that no element hears, leaves its row or
  // column near zero; a row names its element's input channel.
  // A row's measured energy may fall short of its share by what its own noise
  // explains (a weak row at a low SNR): kNoiseAllowance times its noise energy.
  const double least = (total - noise) / (6.0 * options_.dipole_tolerance);
  for (int k = 0; k < 3; ++k) {
    if (row_s[k] + kNoiseAllowance * row_n[k] < least) {
      r.reason_channel = p.channels[k];
      return InvalidReason::kNotDipole;
    }
    if (col_s[k] + kNoiseAllowance * col_n[k] < least) return InvalidReason::kNotDipole;
  }
  if (distance_m > options_.max_range_m) return InvalidReason::kOutOfRange;
  return InvalidReason::kNone;
}

void FramePipeline::set_estimates(const PairSetup& p, const PairRatios& z,
                                  double unsigned_distance_m, PairResult& r) const {
  r.field = signed_field_rotated(z, p.scale, p.rotation);
  r.distance_uncalibrated_m = unsigned_distance_m;
  r.distance_m = p.weights ? calibrated_distance(r.field.theta, *p.weights) : unsigned_distance_m;
  r.pose_valid = false;
  r.pose_calibrated = false;
  r.pose_quality = {};
  if (p.pose_absolute) {
    Eigen::Matrix3d sigma;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        sigma(i, j) = std::sqrt(noise_power_v2_[p.element_slot[i]] * p.noise_shape(i, j) /
                                std::norm(bank_.shunt_phasor(p.coil_slot[j])));
    Eigen::Matrix3d y = estimator::projected_field(z, p.scale, p.pose_rotation);
    if (p.pose_map) {
      y = calibration::apply(*p.pose_map, y);
      sigma = calibration::map_noise(*p.pose_map, sigma);
      r.pose_calibrated = true;
    }
    Eigen::Vector3d offset_m;
    if (options_.weighted_pose) {
      const auto fit = estimator::fit_pose(y, sigma);
      r.pose = fit.pose;
      offset_m = fit.offset_m;
    } else {
      const Eigen::Matrix3d theta =
          p.source == PhaseSource::kRig ? r.field.theta : signed_field_rotated(z, p.scale, p.pose_rotation).theta;
      r.pose = pose_from_field(p.pose_map ? calibration::apply(*p.pose_map, theta) : theta);
      offset_m = r.pose.distance_m * r.pose.direction;
    }
    r.pose_valid = r.pose.rotation_valid;
    if (r.pose_valid) r.pose_quality = pose_quality(y, sigma, offset_m, r.pose.rotation);
  }
  r.valid = std::isfinite(r.distance_m);
  if (!r.valid) r.reason = InvalidReason::kNoSignal;
}

std::vector<Eigen::Matrix3d> FramePipeline::learned_phases() const {
  std::vector<Eigen::Matrix3d> out;
  for (std::size_t i = 0; i < pairs_.size(); ++i)
    out.push_back(estimators_[i].estimate(pairs_[i].prior_rad));
  return out;
}

void FramePipeline::evaluate_ratios(int index, const PairRatios& z, PairResult& r) const {
  const PairSetup& p = pairs_[static_cast<std::size_t>(index)];
  set_estimates(p, z, distance_from_norm(field_norm_unsigned(z, p.scale)), r);
}

}  // namespace metrack
