#pragma once
// The pose estimators against the simulator's truth (docs/dev/architecture.md#pose-bound),
// shared by tests/core/estimator/pose_accuracy_test.cpp and tests/bench/pose_bound_report.cpp:
// one simulated recording through the pipeline, every frame of the chosen pairs kept with its
// truth, each entry's true noise (from the simulator's hardware) and the probes' estimate of it.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/calibration/pose_calibration.h"
#include "core/dsp/sensor_model.h"
#include "core/estimator/field_smoother.h"
#include "core/estimator/pose_fit.h"
#include "core/estimator/pose_smoother.h"
#include "core/pipeline.h"
#include "core/pose.h"
#include "core/pose_bound.h"
#include "core/sim/simulator.h"
#include "core/units.h"

namespace metrack::test {

struct PoseFrame {
  double time_s = 0.0;
  bool valid = false;             // the pipeline's estimate is valid
  PairRatios ratio{}, ratio_fit{};  // the paper's sums and the slope fit's
  Eigen::Matrix3d sigma_probe = Eigen::Matrix3d::Zero();  // per-entry noise from the probes
  Eigen::Vector3d true_offset_m = Eigen::Vector3d::Zero();   // actuator frame
  Eigen::Matrix3d true_rotation = Eigen::Matrix3d::Identity();  // the paper's R
};

struct PairSeries {
  int actuator = 0, sensor = 0;
  Eigen::Matrix3d scale, sigma_true;  // sigma_true: in-phase noise (1/m^3) at the nominal current
  PairRatios unit_rotation{};         // exp(-j phi) of the rig's phases
  calibration::PoseMap pose_map;      // applied to every estimate's field (identity: none)
  std::vector<PoseFrame> frames;
};

// The knee pairs of the gait scenario: A0 (right shank) - S1 (right thigh), A1 - S0 (left).
inline std::vector<std::pair<int, int>> knee_pairs() { return {{0, 1}, {1, 0}}; }

// In-phase noise of each entry (1/m^3) from the simulator's model: thermal-mechanical noise
// flat after the equalizer, electronic noise rising as 1/|H_s| away from resonance; a
// matched filter of L samples passes density * sqrt(fs / L) into each real part.
inline Eigen::Matrix3d true_field_noise(const sim::Simulator& s, int a, int sensor) {
  const Rig& rig = s.rig();
  const auto& hw = s.hardware();
  const Eigen::Matrix3d scale = pair_scale(rig, a, sensor);
  Eigen::Matrix3d sigma;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const auto response =
          dsp::SensorResponse::of(rig.sensors[sensor].elements[i], rig.sample_rate_hz);
      const double h = dsp::sensor_model_magnitude(response, rig.actuators[a].coils[j].frequency_hz);
      const double density = std::hypot(hw.thermal_noise_t_per_rthz, hw.electronic_noise_t_per_rthz / h);
      const double sigma_v = hw.elements[sensor][i].sensitivity_v_per_t * density *
                             std::sqrt(rig.sample_rate_hz / rig.matched_filter_length);
      sigma(i, j) = sigma_v * scale(i, j) / hw.coils[a][j].current_peak_a;
    }
  return sigma;
}

// `seconds` of `scenario` with the rig's (true) element phases, the slope fit on.
inline std::vector<PairSeries> run_pose_study(const sim::Imperfections& imperfections,
                                              sim::Scenario scenario, double seconds,
                                              std::uint64_t seed = 1, double speed = 1.0,
                                              std::vector<std::pair<int, int>> pairs = knee_pairs()) {
  sim::SimulationConfig c;
  c.motion.scenario = scenario;
  c.motion.seed = seed;
  c.motion.speed_m_per_s = speed;
  c.rig_seed = 1;
  c.imperfections = imperfections;
  c.rig_carrier_phases = true;
  if (scenario == sim::Scenario::kWand && !pairs.empty()) {  // the wand moves the first pair
    c.motion.wand_actuator = pairs.front().first;
    c.motion.wand_sensor = pairs.front().second;
    pairs.resize(1);
  }
  sim::Simulator simulator(c);
  PipelineOptions o;
  o.input_channel_count = simulator.channel_count();
  o.amplitude_slopes = true;
  FramePipeline pipeline(simulator.rig(), o);
  const Rig& rig = simulator.rig();
  std::vector<PairSeries> out;
  std::vector<Eigen::Matrix3d> shapes;
  std::vector<double> probes;  // as the pipeline places them
  {
    double lo = 1e300, hi = -1e300;
    for (const auto& act : rig.actuators)
      for (const auto& coil : act.coils) {
        lo = std::min(lo, coil.frequency_hz);
        hi = std::max(hi, coil.frequency_hz);
      }
    const double step = 2.0 * rig.sample_rate_hz / rig.matched_filter_length;
    probes = {lo - step, hi + step};
  }
  for (const auto& [a, s] : pairs) {
    PairSeries p;
    p.actuator = a;
    p.sensor = s;
    p.scale = pair_scale(rig, a, s);
    p.sigma_true = true_field_noise(simulator, a, s);
    p.unit_rotation = phase_rotation(*rig_phases(rig, a, s));
    out.push_back(p);
    shapes.push_back(estimator::entry_noise_shape(rig, a, s, probes));
  }
  const int n = rig.frame_size;
  const int frames = static_cast<int>(seconds * rig.sample_rate_hz / n);
  std::vector<float> buffer(static_cast<std::size_t>(n) * simulator.channel_count());
  FrameResult r = pipeline.make_result();
  std::vector<sim::NodePose> act, sen;
  int element_base[8] = {0};
  for (std::size_t k = 1; k < rig.sensors.size(); ++k)
    element_base[k] = element_base[k - 1] + static_cast<int>(rig.sensors[k - 1].elements.size());
  for (int f = 0; f < frames; ++f) {
    simulator.render(buffer.data(), n);
    pipeline.process_frame(buffer.data(), r);
    if (!r.window_full) continue;
    simulator.node_poses(r.time_s, act, sen);
    for (std::size_t q = 0; q < out.size(); ++q) {
      PairSeries& p = out[q];
      const PairResult& pr = r.pairs[static_cast<std::size_t>(p.actuator * static_cast<int>(rig.sensors.size()) + p.sensor)];
      PoseFrame fr;
      fr.time_s = r.time_s;
      fr.valid = pr.valid;
      fr.ratio = pr.ratio;
      fr.ratio_fit = pr.ratio_fit;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          const double noise_v = r.element_noise_v[static_cast<std::size_t>(element_base[p.sensor] + i)];
          const double current =
              std::abs(r.coil_current_a[static_cast<std::size_t>(rig.coil_index(p.actuator, j))]);
          fr.sigma_probe(i, j) = std::sqrt(noise_v * noise_v * shapes[q](i, j)) / current;
        }
      const auto& ap = act[static_cast<std::size_t>(p.actuator)];
      const auto& sp = sen[static_cast<std::size_t>(p.sensor)];
      fr.true_offset_m = ap.orientation.transpose() * (sp.position_m - ap.position_m);
      fr.true_rotation = (ap.orientation.transpose() * sp.orientation).transpose();
      p.frames.push_back(fr);
    }
  }
  return out;
}

inline std::vector<PairSeries> run_pose_study(const std::string& imperfections,
                                              sim::Scenario scenario, double seconds,
                                              std::uint64_t seed = 1, double speed = 1.0,
                                              std::vector<std::pair<int, int>> pairs = knee_pairs()) {
  return run_pose_study(sim::Imperfections::preset(imperfections), scenario, seconds, seed, speed,
                        std::move(pairs));
}

// The precise estimator's smoothed slope-fit ratios of every frame (8 Hz, offline).
inline std::vector<PairRatios> precise_ratios(const PairSeries& p) {
  std::vector<PairRatios> z;
  std::vector<std::uint8_t> valid;
  for (const auto& f : p.frames) {
    z.push_back(f.ratio_fit);
    valid.push_back(f.valid ? 1 : 0);
  }
  return estimator::smooth_series(z, valid, estimator::offline_smoothing(93.75));
}

// The orientation calibration's training set of one recording: every valid frame's in-phase
// field with the reference's pose. The field of each frame on its own (the slope fit's), not
// the precise estimator's smoothed one: smoothing lags the motion, a model error the map
// would learn (the map fits the field's noise without bias, not a filter's).
inline std::vector<calibration::PoseTrainingSample> pose_training(const PairSeries& p, bool smoothed = false,
                                                                 double max_rate_deg_per_s = 1e9) {
  std::vector<PairRatios> z;
  if (smoothed) {
    z = precise_ratios(p);
  } else {
    for (const auto& f : p.frames) z.push_back(f.ratio_fit);
  }
  std::vector<calibration::PoseTrainingSample> out;
  for (std::size_t k = 0; k < p.frames.size(); ++k) {
    if (!p.frames[k].valid) continue;
    if (k > 0 && k + 1 < p.frames.size()) {
      const auto& f0 = p.frames[k - 1];
      const auto& f1 = p.frames[k + 1];
      const double rate = rad_to_deg(Eigen::AngleAxisd(f0.true_rotation.transpose() * f1.true_rotation).angle()) /
                          (f1.time_s - f0.time_s);
      if (rate > max_rate_deg_per_s) continue;
    }
    out.push_back({estimator::projected_field(z[k], p.scale, p.unit_rotation), p.frames[k].true_offset_m,
                   p.frames[k].true_rotation, p.frames[k].sigma_probe});
  }
  return out;
}

// One estimate of one frame, and its errors against the truth.
struct PoseError {
  bool posed = false;
  double angle_rad = 0.0, position_m = 0.0;
};

inline PoseError pose_error(bool posed, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& offset,
                            const PoseFrame& f) {
  PoseError e;
  e.posed = posed;
  if (!posed) return e;
  e.angle_rad = Eigen::AngleAxisd(rotation.transpose() * f.true_rotation).angle();
  e.position_m = std::min((offset - f.true_offset_m).norm(), (offset + f.true_offset_m).norm());
  return e;
}

struct PoseSummary {
  double angle_median_deg = 0.0, angle_p95_deg = 0.0, position_median_mm = 0.0;
  double posed_share = 0.0;  // of the frames the pipeline found valid
};

inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

inline PoseSummary summarize(const std::vector<PoseError>& errors, const std::vector<PoseFrame>& frames) {
  std::vector<double> a, p;
  long valid = 0;
  for (std::size_t k = 0; k < errors.size(); ++k) {
    if (!frames[k].valid) continue;
    ++valid;
    if (!errors[k].posed) continue;
    a.push_back(rad_to_deg(errors[k].angle_rad));
    p.push_back(1e3 * errors[k].position_m);
  }
  PoseSummary s;
  s.angle_median_deg = quantile(a, 0.5);
  s.angle_p95_deg = quantile(a, 0.95);
  s.position_median_mm = quantile(p, 0.5);
  s.posed_share = valid > 0 ? static_cast<double>(a.size()) / static_cast<double>(valid) : 0.0;
  return s;
}

// The estimators compared (docs/results/accuracy.md#full-relative-pose).
enum class PoseMethod {
  kPaper,          // closed form of the signed |z| field, per frame (today's default)
  kPrecise,        // the same from the precise estimator's smoothed ratios (8 Hz)
  kWeighted,       // noise-weighted fit of the in-phase field, per frame (paper's sums)
  kWeightedFit,    // the same on the slope fit's ratios
  kWeightedSmoothed,  // the slope fit's weighted poses, smoothed on SO(3) x R^3
  kPreciseWeighted,   // the weighted fit of the precise estimator's smoothed ratios
};

inline std::vector<PoseError> estimate(const PairSeries& p, PoseMethod m,
                                       const estimator::PoseSmootherOptions& smoothing = {}) {
  std::vector<PoseError> out(p.frames.size());
  const auto weighted = [&](const PairRatios& z, const PoseFrame& f) {
    return estimator::fit_pose(calibration::apply(p.pose_map, estimator::projected_field(z, p.scale, p.unit_rotation)),
                               calibration::map_noise(p.pose_map, f.sigma_probe));
  };
  const auto closed = [&](const PairRatios& z) {
    return pose_from_field(calibration::apply(p.pose_map, signed_field_rotated(z, p.scale, p.unit_rotation).theta));
  };
  if (m == PoseMethod::kPrecise || m == PoseMethod::kPreciseWeighted) {
    const auto smoothed = precise_ratios(p);
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (m == PoseMethod::kPreciseWeighted) {
        const auto fit = weighted(smoothed[k], p.frames[k]);
        out[k] = pose_error(p.frames[k].valid && fit.pose.rotation_valid, fit.pose.rotation, fit.offset_m,
                            p.frames[k]);
        continue;
      }
      const RelativePose pose = closed(smoothed[k]);
      out[k] = pose_error(p.frames[k].valid && pose.rotation_valid, pose.rotation,
                          pose.distance_m * pose.direction, p.frames[k]);
    }
    return out;
  }
  if (m == PoseMethod::kWeightedSmoothed) {
    std::vector<estimator::PoseSample> in(p.frames.size());
    for (std::size_t k = 0; k < in.size(); ++k) {
      const auto fit = weighted(p.frames[k].ratio_fit, p.frames[k]);
      in[k] = {p.frames[k].valid && fit.pose.rotation_valid, fit.pose.rotation, fit.offset_m};
    }
    const auto s = estimator::smooth_poses(in, smoothing);
    for (std::size_t k = 0; k < out.size(); ++k)
      out[k] = pose_error(s[k].valid, s[k].rotation, s[k].offset_m, p.frames[k]);
    return out;
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    const PoseFrame& f = p.frames[k];
    if (m == PoseMethod::kPaper) {
      const RelativePose pose = closed(f.ratio);
      out[k] = pose_error(f.valid && pose.rotation_valid, pose.rotation, pose.distance_m * pose.direction, f);
    } else {
      const auto fit = weighted(m == PoseMethod::kWeighted ? f.ratio : f.ratio_fit, f);
      out[k] = pose_error(f.valid && fit.pose.rotation_valid, fit.pose.rotation, fit.offset_m, f);
    }
  }
  return out;
}

}  // namespace metrack::test
