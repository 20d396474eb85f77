// Spatial calibration speed (DESIGN 4): the paper's GD and LM on realistic training sets:
// 45,000 frames per pair (8 min at 93.75 Hz), one pair and all 8 pairs of the 2 x 4 rig,
// on one core and in parallel on every core (one pair per task, as `metrack calibrate`
// trains them: io/jobs/calibrate.cpp). Targets (issue 11, on the reference Xeon): all 8
// pairs with paper GD <= 10 s, with LM <= 0.3 s.
// Data: ideal dipole matrices distorted per coil column (5 % gain spread, 4 deg axis
// tilt), plus a fixed noise floor of 0.01 1/m^3 per entry (~0.2 % of the field at 0.6 m,
// as the simulator's sensor noise), in two geometries:
//   Wand: all directions and orientations at 0.1-0.6 m (the paper's scenario A). The cost
//         is well conditioned and the paper's GD converges in ~100 iterations.
//   Gait: directions and orientations within ~8 deg of one pose at 0.2-0.5 m (a body-worn
//         pair, scenario B). Ill conditioned: GD runs its full 2000 iterations, the worst
//         case for its time.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "core/calibration/levenberg_marquardt.h"
#include "core/calibration/paper_gd.h"
#include "core/calibration/time_alignment.h"
#include "tests/core/calibration/synthetic_data.h"

namespace {

using metrack::calibration::CalibrationProblem;
using metrack::calibration::FitResult;
using metrack::calibration::TrainingSample;

constexpr std::size_t kSamplesPerPair = 45000;
constexpr int kPairs = 8;

enum class Geometry { wand, gait };

const std::vector<std::vector<TrainingSample>>& pair_data(Geometry geometry) {
  const auto make = [](Geometry g) {
    std::vector<std::vector<TrainingSample>> d;
    metrack::sim::Rng rng(2025);
    for (int p = 0; p < kPairs; ++p) {
      const auto distortions = metrack::calibration::testing::random_distortions(rng, 0.05, 4.0);
      d.push_back(g == Geometry::wand ? metrack::calibration::testing::make_samples(
                                            distortions, kSamplesPerPair, rng, 0.1, 0.6, 0.01)
                                      : metrack::calibration::testing::make_gait_like_samples(
                                            distortions, kSamplesPerPair, rng, 8.0, 0.01));
    }
    return d;
  };
  static const std::vector<std::vector<TrainingSample>> wand = make(Geometry::wand);
  static const std::vector<std::vector<TrainingSample>> gait = make(Geometry::gait);
  return geometry == Geometry::wand ? wand : gait;
}

template <typename Fit>
void run_pairs(benchmark::State& state, Geometry geometry, int pairs, Fit fit) {
  const auto& data = pair_data(geometry);
  double iterations = 0.0;
  double evaluations = 0.0;
  double rmse_before = 0.0;
  double rmse_after = 0.0;
  for (auto _ : state) {
    iterations = evaluations = rmse_before = rmse_after = 0.0;
    for (int p = 0; p < pairs; ++p) {
      // Building the problem is part of calibrating a pair, so it is timed too.
      const CalibrationProblem problem(data[p]);
      const FitResult r = fit(problem);
      benchmark::DoNotOptimize(r.weights);
      iterations += r.iterations;
      evaluations += static_cast<double>(r.cost_evaluations);
      rmse_before += std::sqrt(r.cost_before_m2) / pairs;
      rmse_after += std::sqrt(r.cost_after_m2) / pairs;
    }
  }
  state.counters["iterations"] = iterations;
  state.counters["cost_evals"] = evaluations;
  state.counters["rmse_before_mm"] = 1e3 * rmse_before;
  state.counters["rmse_after_mm"] = 1e3 * rmse_after;
  state.SetItemsProcessed(state.iterations() * pairs);
}

// All pairs on every core: std::thread::hardware_concurrency() workers take the next
// pair from a shared counter, as io/jobs/calibrate.cpp's train_calibration does (core/
// has no threads). Wall time is what counts (UseRealTime).
template <typename Fit>
void run_pairs_parallel(benchmark::State& state, Geometry geometry, Fit fit) {
  const auto& data = pair_data(geometry);
  const int threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, kPairs);
  std::vector<FitResult> results(kPairs);
  for (auto _ : state) {
    std::atomic<int> next{0};
    const auto worker = [&] {
      for (int p = next++; p < kPairs; p = next++) {
        const CalibrationProblem problem(data[p]);
        results[p] = fit(problem);
      }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    benchmark::DoNotOptimize(results.data());
  }
  double iterations = 0.0;
  double evaluations = 0.0;
  double rmse_before = 0.0;
  double rmse_after = 0.0;
  for (const FitResult& r : results) {
    iterations += r.iterations;
    evaluations += static_cast<double>(r.cost_evaluations);
    rmse_before += std::sqrt(r.cost_before_m2) / kPairs;
    rmse_after += std::sqrt(r.cost_after_m2) / kPairs;
  }
  state.counters["threads"] = threads;
  state.counters["iterations"] = iterations;
  state.counters["cost_evals"] = evaluations;
  state.counters["rmse_before_mm"] = 1e3 * rmse_before;
  state.counters["rmse_after_mm"] = 1e3 * rmse_after;
  state.SetItemsProcessed(state.iterations() * kPairs);
}

FitResult paper_gd(const CalibrationProblem& p) {
  return metrack::calibration::paper_gradient_descent(p);
}
FitResult lm(const CalibrationProblem& p) {
  return metrack::calibration::levenberg_marquardt(p);
}

void BM_PaperGd_Wand_OnePair(benchmark::State& s) {
  run_pairs(s, Geometry::wand, 1, paper_gd);
}
void BM_PaperGd_Wand_AllPairs(benchmark::State& s) {
  run_pairs(s, Geometry::wand, kPairs, paper_gd);
}
void BM_PaperGd_Gait_OnePair(benchmark::State& s) {
  run_pairs(s, Geometry::gait, 1, paper_gd);
}
void BM_PaperGd_Gait_AllPairs(benchmark::State& s) {
  run_pairs(s, Geometry::gait, kPairs, paper_gd);
}
void BM_Lm_Wand_OnePair(benchmark::State& s) {
  run_pairs(s, Geometry::wand, 1, lm);
}
void BM_Lm_Wand_AllPairs(benchmark::State& s) {
  run_pairs(s, Geometry::wand, kPairs, lm);
}
void BM_Lm_Gait_OnePair(benchmark::State& s) {
  run_pairs(s, Geometry::gait, 1, lm);
}
void BM_Lm_Gait_AllPairs(benchmark::State& s) {
  run_pairs(s, Geometry::gait, kPairs, lm);
}
void BM_PaperGd_Wand_AllPairsAllCores(benchmark::State& s) {
  run_pairs_parallel(s, Geometry::wand, paper_gd);
}
void BM_PaperGd_Gait_AllPairsAllCores(benchmark::State& s) {
  run_pairs_parallel(s, Geometry::gait, paper_gd);
}
void BM_Lm_Wand_AllPairsAllCores(benchmark::State& s) {
  run_pairs_parallel(s, Geometry::wand, lm);
}
void BM_Lm_Gait_AllPairsAllCores(benchmark::State& s) {
  run_pairs_parallel(s, Geometry::gait, lm);
}

// The inner loops on their own, per 45,000-sample pair.
void BM_CostAndGradient(benchmark::State& state) {
  const CalibrationProblem problem(pair_data(Geometry::gait)[0]);
  const metrack::PairWeights w = metrack::identity_weights();
  metrack::PairWeights g{};
  for (auto _ : state) benchmark::DoNotOptimize(problem.cost_and_gradient(w, g));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(problem.sample_count()));
}

// One line-search trial; Arg = alpha. At identity the gradient of these data is ~1e-3, so
// alpha = 10 stays on the polynomial path (|h| <= 0.02) and alpha = 1000 takes the root.
void BM_LineCostTrial(benchmark::State& state) {
  const CalibrationProblem problem(pair_data(Geometry::gait)[0]);
  const metrack::PairWeights w = metrack::identity_weights();
  metrack::PairWeights g{};
  metrack::calibration::LineCost line;
  line.prepare_descent(problem, w, g);
  const double alpha = static_cast<double>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(line.cost_m2(alpha));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(problem.sample_count()));
}

// Cost, gradient and the next line in one call: the per-iteration work besides trials.
void BM_PrepareDescent(benchmark::State& state) {
  const CalibrationProblem problem(pair_data(Geometry::gait)[0]);
  const metrack::PairWeights w = metrack::identity_weights();
  metrack::PairWeights g{};
  metrack::calibration::LineCost line;
  for (auto _ : state) benchmark::DoNotOptimize(line.prepare_descent(problem, w, g));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(problem.sample_count()));
}

void BM_NormalEquations(benchmark::State& state) {
  const CalibrationProblem problem(pair_data(Geometry::gait)[0]);
  const metrack::PairWeights w = metrack::identity_weights();
  metrack::calibration::NormalMatrix jtj;
  metrack::calibration::WeightVector jtr;
  for (auto _ : state) benchmark::DoNotOptimize(problem.normal_equations(w, jtj, jtr));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(problem.sample_count()));
}

// The calibration wizard's time alignment (issue 11: alignment and loading of
// 10 minutes of recordings <= 2 s): 8 pairs, 56,250 ME frames each against a
// 200 Hz reference, the whole +-2 s search.
void BM_AlignTenMinutes(benchmark::State& state) {
  using metrack::calibration::TimeSeries;
  std::vector<TimeSeries> me(8), reference(8);
  for (int p = 0; p < 8; ++p) {
    const auto truth = [p](double t) {
      return 0.3 + 0.05 * std::sin(2.1 * t + p) + 0.03 * std::sin(5.3 * t + 2.0 * p);
    };
    for (int k = 0; k < 56250; ++k) {
      me[p].time_s.push_back(k / 93.75);
      me[p].value.push_back(0.8 * truth(k / 93.75) + 0.05);
    }
    for (int i = 0; i < 120000; ++i) {
      reference[p].time_s.push_back(i / 200.0);
      reference[p].value.push_back(truth(i / 200.0 + 0.137));
    }
  }
  for (auto _ : state)
    benchmark::DoNotOptimize(metrack::calibration::align_reference(me, reference));
}

}  // namespace

BENCHMARK(BM_AlignTenMinutes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CostAndGradient)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LineCostTrial)->Arg(10)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PrepareDescent)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NormalEquations)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperGd_Wand_OnePair)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PaperGd_Wand_AllPairs)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PaperGd_Gait_OnePair)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PaperGd_Gait_AllPairs)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Lm_Wand_OnePair)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Lm_Wand_AllPairs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Lm_Gait_OnePair)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Lm_Gait_AllPairs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PaperGd_Wand_AllPairsAllCores)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(BM_PaperGd_Gait_AllPairsAllCores)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(BM_Lm_Wand_AllPairsAllCores)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Lm_Gait_AllPairsAllCores)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
