#include "core/sim/simulator.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace metrack::sim {

namespace {
// Geometry is evaluated every kChunk samples and interpolated linearly in
// between: at 3 kHz the interpolation error of gait motion is far below a
// micrometre, and the cost of the dipole sums drops sixteenfold.
constexpr int kChunk = 16;
constexpr double kArtefactField = 0.3e-9;  // T/sqrt(Hz) at the peak of a heel strike
}  // namespace

void attach_true_carrier_phases(Rig& rig, const TrueHardware& hw) {
  const auto phases = true_carrier_phases(rig, hw);
  for (std::size_t s = 0; s < rig.sensors.size(); ++s)
    for (std::size_t i = 0; i < rig.sensors[s].elements.size(); ++i)
      rig.sensors[s].elements[i].carrier_phase_rad = phases[s][i];
}

Simulator::Simulator(SimulationConfig config)
    : config_(std::move(config)),
      hw_(TrueHardware::draw(config_.rig, config_.rig_seed, config_.imperfections)),
      motion_(config_.motion),
      noise_rng_(Rng(config_.motion.seed).fork(0xa0d1u)) {
  validate_rig(config_.rig);
  // Each rig seed is another physical rig: its description says so, so that a
  // calibration trained on one is recognized on another (rig_fingerprint).
  if (config_.rig.rig_id.empty())
    config_.rig.rig_id = "simulated, rig seed " + std::to_string(config_.rig_seed);
  if (config_.rig_carrier_phases) attach_true_carrier_phases(config_.rig, hw_);
  const Rig& rig = config_.rig;
  fs_ = rig.sample_rate_hz;
  channels_ = rig.required_input_channels();
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t j = 0; j < rig.actuators[a].coils.size(); ++j) {
      const Coil& c = rig.actuators[a].coils[j];
      omega_.push_back(kTwoPi * c.frequency_hz / fs_);
      frequency_hz_.push_back(c.frequency_hz);
      shunt_channel_.push_back(c.current_channel);
      coils_.push_back(hw_.coils[a][j]);
      coil_actuator_.push_back(static_cast<int>(a));
    }
  for (std::size_t s = 0; s < rig.sensors.size(); ++s)
    for (std::size_t i = 0; i < rig.sensors[s].elements.size(); ++i) {
      element_channel_.push_back(rig.sensors[s].elements[i].input_channel);
      elements_.push_back(hw_.elements[s][i]);
      element_sensor_.push_back(static_cast<int>(s));
    }
  n_coils_ = static_cast<int>(coils_.size());
  n_elements_ = static_cast<int>(elements_.size());
  coil_scale_.assign(n_coils_, 1.0);
  osc_.assign(n_coils_, {});
  step_.assign(n_coils_, {});
  for (int j = 0; j < n_coils_; ++j) step_[j] = std::polar(1.0, omega_[j]);
  filter_state_.assign(n_elements_, {});
  amp_start_.assign(static_cast<std::size_t>(n_elements_) * n_coils_, {});
  amp_end_ = amp_start_;
  shunt_start_.assign(n_coils_, {});
  shunt_end_ = shunt_start_;
  artefact_start_.assign(n_elements_, 0.0);
  artefact_end_ = artefact_start_;
  for (int e = 0; e < n_elements_; ++e)
    for (int j = 0; j < n_coils_; ++j) {
      const double f = frequency_hz_[j];
      // Constant per (element, coil): the coil current's phase, the channel
      // delay's phase and (resonator_phase mode) the imposed phase.
      term_phase_.push_back(std::polar(1.0, coils_[j].current_phase_rad -
                                                kTwoPi * f * elements_[e].delay_s +
                                                elements_[e].carrier_phase_shift_rad[j]));
    }
  const double half_band = std::sqrt(fs_ / 2.0);  // white noise: sigma = density * sqrt(fs/2)
  thermal_sigma_t_ = hw_.thermal_noise_t_per_rthz * half_band;
  shunt_sigma_v_ = hw_.shunt_noise_v_per_rthz * half_band;
  for (const auto& e : elements_)
    electronic_sigma_v_.push_back(e.sensitivity_v_per_t * hw_.electronic_noise_t_per_rthz *
                                  half_band);
  if (hw_.mains_field_t > 0.0) {
    Rng r = Rng(config_.rig_seed).fork(0x3a175u);
    for (int h = static_cast<int>(std::ceil(7300.0 / hw_.mains_hz)); h * hw_.mains_hz <= 7800.0;
         ++h) {
      mains_hz_.push_back(h * hw_.mains_hz);
      mains_phase_.push_back(r.uniform(0.0, kTwoPi));
      mains_step_.push_back(std::polar(1.0, kTwoPi * h * hw_.mains_hz / fs_));
    }
    mains_osc_.resize(mains_hz_.size());
  }
  // Pre-roll: the coils were on before the recording started.
  if (config_.start_sample < 0) throw Error("simulator: start_sample must not be negative");
  const SampleIndex start = config_.start_sample;
  n_ = start - static_cast<SampleIndex>(std::llround(config_.preroll_s * fs_ / kChunk)) * kChunk;
  std::vector<float> scratch(static_cast<std::size_t>(kChunk) * 64 * channels_);
  while (n_ < start)
    render(scratch.data(), static_cast<int>(std::min<SampleIndex>(start - n_, kChunk * 64)));
}

void Simulator::set_coil_current_scale(int coil, double scale) {
  coil_scale_.at(coil) = scale;
}

void Simulator::node_poses(double t, std::vector<NodePose>& a, std::vector<NodePose>& s) const {
  motion_.poses(t, a, s);
}

double Simulator::true_distance_m(int actuator, int sensor, double t) const {
  std::vector<NodePose> a, s;
  motion_.poses(t, a, s);
  return (s.at(sensor).position_m - a.at(actuator).position_m).norm();
}

std::complex<double> Simulator::carrier(int coil, SampleIndex n) const {
  // The carrier's own frequency, not omega * fs / 2 pi: that round trip is off
  // by ~1e-16 relative, which 10 days in is 5e-6 rad of phase.
  const double f = frequency_hz_[coil];
  const long double cycles = std::fmod(static_cast<long double>(f) * static_cast<long double>(n),
                                       static_cast<long double>(fs_)) /
                             static_cast<long double>(fs_);
  return std::polar(1.0, kTwoPi * static_cast<double>(cycles));
}

// Amplitudes at sample n_end (the end of the chunk being rendered).
void Simulator::update_chunk_end(SampleIndex n_end) {
  const double t = static_cast<double>(n_end) / fs_;
  motion_.poses(t, act_pose_, sen_pose_);
  const auto& imp = config_.imperfections;
  std::vector<double> current(n_coils_);
  for (int j = 0; j < n_coils_; ++j) {
    const TrueCoil& c = coils_[j];
    current[j] = c.current_peak_a * coil_scale_[j] *
                 (1.0 + c.drift_depth * std::sin(kTwoPi * c.drift_hz * t + c.drift_phase_rad));
    const double f = frequency_hz_[j];
    shunt_end_[j] = std::polar(current[j] * config_.rig.shunt_ohm,
                               c.current_phase_rad - kTwoPi * f * c.shunt_delay_s);
  }
  for (int e = 0; e < n_elements_; ++e) {
    const NodePose& sp = sen_pose_[element_sensor_[e]];
    const Eigen::Vector3d n_world = sp.orientation * elements_[e].axis;
    for (int j = 0; j < n_coils_; ++j) {
      const NodePose& ap = act_pose_[coil_actuator_[j]];
      const Eigen::Vector3d d = sp.position_m - ap.position_m;
      const double r = d.norm();
      const Eigen::Vector3d u = d / r;
      const Eigen::Vector3d m = ap.orientation * coils_[j].axis;
      // Field per ampere of coil j at the element (T/A), projected on its axis.
      const double k = kMu0 * coils_[j].moment_per_ampere_m2 / (4.0 * kPi * r * r * r);
      const double coupling = k * (3.0 * m.dot(u) * u.dot(n_world) - m.dot(n_world));
      const std::size_t ej = static_cast<std::size_t>(e) * n_coils_ + j;
      amp_end_[ej] = (coupling * current[j]) * term_phase_[ej];
    }
    double artefact = 0.0;
    if (imp.motion_artefacts && config_.motion.scenario == Scenario::kGait &&
        MotionModel::sensor_is_body_worn(element_sensor_[e])) {
      // S0 is on the left thigh (leg 1), S1 on the right (leg 0).
      const int leg = element_sensor_[e] == 0 ? 1 : 0;
      double ph = motion_.stride_phase(t, leg);
      if (ph > 0.5) ph -= 1.0;
      artefact = std::exp(-(ph * ph) / (0.03 * 0.03));
    }
    artefact_end_[e] = artefact;
  }
}

void Simulator::render(float* out, int frames) {
  const double fs_v = config_.rig.input_full_scale_v;
  const double artefact_sigma = kArtefactField * std::sqrt(fs_ / 2.0);
  int done = 0;
  while (done < frames) {
    // Chunks are aligned to multiples of kChunk in global sample index.
    const SampleIndex chunk_start = n_ - (((n_ % kChunk) + kChunk) % kChunk);
    const SampleIndex chunk_end = chunk_start + kChunk;
    if (!have_chunk_end_ || n_ == chunk_start) {
      if (!have_chunk_end_) {
        update_chunk_end(chunk_start);
        have_chunk_end_ = true;
      }
      amp_start_ = amp_end_;
      shunt_start_ = shunt_end_;
      artefact_start_ = artefact_end_;
      update_chunk_end(chunk_end);
    }
    const int count = static_cast<int>(std::min<SampleIndex>(chunk_end - n_, frames - done));
    auto& osc = osc_;
    auto& step = step_;
    for (int j = 0; j < n_coils_; ++j) osc[j] = carrier(j, n_);
    // Mains harmonics as oscillators too, set exactly at the chunk's start.
    const double t0 = static_cast<double>(n_) / fs_;
    for (std::size_t h = 0; h < mains_hz_.size(); ++h)
      mains_osc_[h] = std::polar(hw_.mains_field_t,
                                 kTwoPi * std::fmod(mains_hz_[h] * t0, 1.0) + mains_phase_[h]);
    for (int m = 0; m < count; ++m, ++n_) {
      const double w = static_cast<double>(n_ - chunk_start) / kChunk;
      float* frame = out + static_cast<std::size_t>(done + m) * channels_;
      std::fill(frame, frame + channels_, 0.0f);
      double mains = 0.0;
      for (std::size_t h = 0; h < mains_hz_.size(); ++h) {
        mains += mains_osc_[h].real();
        mains_osc_[h] *= mains_step_[h];
      }
      for (int e = 0; e < n_elements_; ++e) {
        double field = 0.0;
        const auto* a0 = &amp_start_[static_cast<std::size_t>(e) * n_coils_];
        const auto* a1 = &amp_end_[static_cast<std::size_t>(e) * n_coils_];
        for (int j = 0; j < n_coils_; ++j)
          field += (((1.0 - w) * a0[j] + w * a1[j]) * osc[j]).real();
        field += elements_[e].mains_coupling * mains;
        if (thermal_sigma_t_ > 0.0) field += thermal_sigma_t_ * noise_rng_.normal();
        const double art = (1.0 - w) * artefact_start_[e] + w * artefact_end_[e];
        if (art > 1e-6) field += art * artefact_sigma * noise_rng_.normal();
        double v = elements_[e].sensitivity_v_per_t *
                   filter_state_[e].process(elements_[e].response, field);
        if (electronic_sigma_v_[e] > 0.0) v += electronic_sigma_v_[e] * noise_rng_.normal();
        frame[element_channel_[e]] = static_cast<float>(std::clamp(v / fs_v, -1.0, 1.0));
      }
      for (int j = 0; j < n_coils_; ++j) {
        double v = (((1.0 - w) * shunt_start_[j] + w * shunt_end_[j]) * osc[j]).real();
        if (shunt_sigma_v_ > 0.0) v += shunt_sigma_v_ * noise_rng_.normal();
        frame[shunt_channel_[j]] = static_cast<float>(std::clamp(v / fs_v, -1.0, 1.0));
      }
      for (int j = 0; j < n_coils_; ++j) osc[j] *= step[j];
    }
    done += count;
  }
}

}  // namespace metrack::sim
