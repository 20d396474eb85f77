// The pose estimators of the knee pairs against the Cramér–Rao bound
// (docs/dev/architecture.md#pose-bound; the figures in docs/results/accuracy.md#pose-bound).
//
//   bench_pose report [seconds=20] [seed=1] [cutoff_hz=6]   the tables (plain text)
//   bench_pose calibration [wand_s=30] [gait_s=20]          the orientation calibration's tables
//   bench_pose [Google Benchmark flags]                     the weighted fit's and the
//                                                           pose quality's cost per frame
//
// For each hardware preset: per knee pair, the single-frame bound (median over the frames of
// the efficient estimator's median angle and position error, from the simulator's own noise
// model), the bound after smoothing at the stated bandwidth (the frames' noise is correlated:
// core/pose_bound.h, smoothing_variance_factor), and each estimator's median (p95) angle,
// median position error and share of valid frames posed.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/support/pose_study.h"

namespace {

using metrack::test::PoseMethod;

void report(double seconds, std::uint64_t seed, double cutoff_hz) {
  using namespace metrack;
  const double frame_rate = 48000.0 / 512.0;
  estimator::PoseSmootherOptions smoothing;
  smoothing.cutoff_hz = cutoff_hz;
  const auto taps = estimator::lowpass_taps(cutoff_hz, frame_rate, smoothing.half_taps,
                                            smoothing.kaiser_beta);
  const double factor = smoothing_variance_factor(taps, 512, 1920);
  const auto precise_taps = estimator::lowpass_taps(8.0, frame_rate, 40, 6.0);
  std::printf("gait 1 m/s, %.0f s, seed %llu, rig seed 1; smoothing %.1f Hz: variance x %.3f "
              "(ideal low-pass %.3f; white frames would give 2B/frame rate = %.3f); "
              "the precise estimator's 8 Hz: x %.3f\n",
              seconds, static_cast<unsigned long long>(seed), cutoff_hz, factor,
              ideal_lowpass_variance_factor(cutoff_hz, 0.04), 2.0 * cutoff_hz / frame_rate,
              smoothing_variance_factor(precise_taps, 512, 1920));
  const char* names[] = {"paper (closed form)", "precise (closed form, 8 Hz ratios)",
                         "weighted fit, paper sums", "weighted fit, slope fit",
                         "weighted fit + SO(3) smoothing", "weighted fit of 8 Hz ratios"};
  const PoseMethod methods[] = {PoseMethod::kPaper, PoseMethod::kPrecise, PoseMethod::kWeighted,
                                PoseMethod::kWeightedFit, PoseMethod::kWeightedSmoothed,
                                PoseMethod::kPreciseWeighted};
  for (const char* preset : {"none", "noise-only", "default"}) {
    const auto study = test::run_pose_study(preset, sim::Scenario::kGait, seconds, seed);
    std::printf("\n== %s ==\n", preset);
    for (const auto& p : study) {
      std::vector<double> a, pos, a_s, pos_s, probe_ratio;
      for (const auto& f : p.frames) {
        const PoseBound b = pose_bound(f.true_offset_m, f.true_rotation, p.sigma_true);
        if (!b.valid) continue;
        a.push_back(rad_to_deg(b.orientation_median_rad));
        pos.push_back(1e3 * b.position_median_m);
        const PoseBound s = scaled_bound(b, factor);
        a_s.push_back(rad_to_deg(s.orientation_median_rad));
        pos_s.push_back(1e3 * s.position_median_m);
        if (f.sigma_probe.minCoeff() > 0.0)
          probe_ratio.push_back((f.sigma_probe.array() / p.sigma_true.array()).mean());
      }
      std::printf("A%d-S%d  bound, one frame: %.3f deg, %.2f mm; smoothed at %.1f Hz: %.3f deg, "
                  "%.2f mm (medians over frames); probes' noise / model's: %.2f\n",
                  p.actuator, p.sensor, test::quantile(a, 0.5), test::quantile(pos, 0.5), cutoff_hz,
                  test::quantile(a_s, 0.5), test::quantile(pos_s, 0.5),
                  test::quantile(probe_ratio, 0.5));
      for (int m = 0; m < 6; ++m) {
        const auto s = test::summarize(test::estimate(p, methods[m], smoothing), p.frames);
        std::printf("  %-36s %7.3f deg (p95 %7.3f)  %7.2f mm  posed %5.1f %%\n", names[m],
                    s.angle_median_deg, s.angle_p95_deg, s.position_median_mm, 100.0 * s.posed_share);
      }
    }
  }
}

// The orientation calibration (docs/results/accuracy.md#orientation-calibration): the knee pairs
// of a gait (seed 2, another subject than seed 1) before and after a map learnt from a wand
// recording of the pair (seed 1) or from the seed-1 gait itself; and with one imperfection on at
// a time, where the orientation error comes from.
void calibration_report(double wand_s, double gait_s) {
  using namespace metrack;
  const auto line = [](const char* what, const test::PoseSummary& s) {
    std::printf("  %-40s %6.2f deg (p95 %6.2f)  %6.1f mm  posed %5.1f %%\n", what, s.angle_median_deg,
                s.angle_p95_deg, s.position_median_mm, 100.0 * s.posed_share);
  };
  std::printf("orientation calibration: wand %.0f s (seed 1) or gait %.0f s (seed 1) -> gait %.0f s "
              "(seed 2), 1 m/s, rig seed 1\n", wand_s, gait_s, gait_s);
  for (const char* preset : {"none", "noise-only", "default"}) {
    auto gait = test::run_pose_study(preset, sim::Scenario::kGait, gait_s, 2);
    const auto train_gait = test::run_pose_study(preset, sim::Scenario::kGait, gait_s, 1);
    std::printf("\n== %s ==\n", preset);
    for (std::size_t q = 0; q < gait.size(); ++q) {
      auto& p = gait[q];
      const auto wand = test::run_pose_study(preset, sim::Scenario::kWand, wand_s, 1, 1.0, {{p.actuator, p.sensor}});
      std::vector<double> bound;
      for (std::size_t k = 0; k < p.frames.size(); k += 10) {
        const PoseBound b = pose_bound(p.frames[k].true_offset_m, p.frames[k].true_rotation, p.sigma_true);
        if (b.valid) bound.push_back(rad_to_deg(b.orientation_median_rad));
      }
      std::printf("A%d-S%d  bound, one frame: %.2f deg\n", p.actuator, p.sensor, test::quantile(bound, 0.5));
      for (const bool wand_map : {false, true}) {
        p.pose_map = {};
        const char* tag = wand_map ? "wand" : "gait";
        {
          const auto fit = calibration::fit_pose_map(test::pose_training(wand_map ? wand.front() : train_gait[q]));
          if (wand_map) {
            p.pose_map = {};
            line("paper, uncalibrated", test::summarize(test::estimate(p, PoseMethod::kPaper), p.frames));
            line("precise, uncalibrated", test::summarize(test::estimate(p, PoseMethod::kPreciseWeighted), p.frames));
          }
          p.pose_map = fit.map;
          std::printf("  map from the %s: %zu samples, relative field error %.4f -> %.4f\n", tag, fit.samples,
                      fit.relative_rms_before, fit.relative_rms_after);
          line((std::string("paper, ") + tag + " map").c_str(),
               test::summarize(test::estimate(p, PoseMethod::kPaper), p.frames));
          line((std::string("precise, ") + tag + " map").c_str(),
               test::summarize(test::estimate(p, PoseMethod::kPreciseWeighted), p.frames));
        }
      }
    }
  }
  std::printf("\n== one imperfection at a time (noise on), precise, uncalibrated -> wand map ==\n");
  const char* names[] = {"element and coil axes", "constants' spread", "physical resonators",
                         "channel delays", "current spread", "current drift", "mains"};
  for (int k = 0; k < 7; ++k) {
    sim::Imperfections imp = sim::Imperfections::preset("noise-only");
    bool* flag[] = {&imp.axis_tilt, &imp.constant_spread, &imp.physical_resonator, &imp.channel_delay,
                    &imp.current_spread, &imp.current_drift, &imp.mains};
    *flag[k] = true;
    auto gait = test::run_pose_study(imp, sim::Scenario::kGait, gait_s, 2);
    std::printf("%-24s", names[k]);
    for (auto& p : gait) {
      const auto before = test::summarize(test::estimate(p, PoseMethod::kPreciseWeighted), p.frames);
      const auto wand = test::run_pose_study(imp, sim::Scenario::kWand, wand_s, 1, 1.0, {{p.actuator, p.sensor}});
      p.pose_map = calibration::fit_pose_map(test::pose_training(wand.front())).map;
      const auto after = test::summarize(test::estimate(p, PoseMethod::kPreciseWeighted), p.frames);
      std::printf("  A%d-S%d %5.2f -> %5.2f deg", p.actuator, p.sensor, before.angle_median_deg,
                  after.angle_median_deg);
    }
    std::printf("\n");
  }
}

void BM_PoseQuality(benchmark::State& state) {
  using namespace metrack;
  const Eigen::Vector3d offset(0.25, 0.1, -0.12);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d field = dipole_field_matrix(offset, r.transpose());
  const Eigen::Matrix3d sigma = Eigen::Matrix3d::Constant(1e-3 * field.norm());
  for (auto _ : state) benchmark::DoNotOptimize(pose_quality(field, sigma, offset, r));
}
BENCHMARK(BM_PoseQuality);

void BM_WeightedPoseFit(benchmark::State& state) {
  using namespace metrack;
  const Eigen::Vector3d offset(0.25, 0.1, -0.12);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Matrix3d field = dipole_field_matrix(offset, r.transpose());
  field(0, 1) += 2e-3 * field.norm();
  const Eigen::Matrix3d sigma = Eigen::Matrix3d::Constant(1e-3 * field.norm());
  for (auto _ : state) benchmark::DoNotOptimize(estimator::fit_pose(field, sigma));
}
BENCHMARK(BM_WeightedPoseFit);

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "report") {
    report(argc > 2 ? std::atof(argv[2]) : 20.0,
           argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1, argc > 4 ? std::atof(argv[4]) : 6.0);
    return 0;
  }
  if (argc >= 2 && std::string(argv[1]) == "calibration") {
    calibration_report(argc > 2 ? std::atof(argv[2]) : 30.0, argc > 3 ? std::atof(argv[3]) : 20.0);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
