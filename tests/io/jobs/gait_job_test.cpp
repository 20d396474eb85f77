// `metrack gait` on simulated treadmill sessions (issue 12): stride time and
// cadence against the simulator's own stride phase (its truth), and each
// stride's range of the knee-pair distance against the range of the
// reference distances the session stores (the simulator's true distances).
#include "io/jobs/gait.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/sim/motion.h"
#include "io/jobs/record.h"
#include "io/jobs/simulate.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using gait::Leg;

// motion.cpp: the swing-phase knee flexion peaks at stride phase 0.72, where
// the thigh-shank distance is smallest; the stride events sit there.
constexpr double kSwingPeakPhase = 0.72;

std::vector<double> phase_crossings(const sim::MotionModel& m, int leg, double t0, double t1) {
  std::vector<double> out;
  const double dt = 0.001;
  const auto rel = [&](double t) {
    const double d = m.stride_phase(t, leg) - kSwingPeakPhase;
    return d - std::floor(d);
  };
  for (double t = t0; t + dt <= t1; t += dt) {
    const double a = rel(t), b = rel(t + dt);
    if (b < a) out.push_back(t + (1.0 - a) / (1.0 - a + b) * dt);
  }
  return out;
}

struct SimSession {
  std::string path;
  SimulateOptions simulation;
};

SimSession record_gait(const test::TempDir& dir, double speed, double duration_s,
                       std::uint64_t seed) {
  RecordOptions o;
  o.source.kind = SourceKind::kSimulated;
  o.source.fast = true;
  o.source.simulation.scenario = "gait";
  o.source.simulation.speed_m_per_s = speed;
  o.source.simulation.seed = seed;
  o.source.simulation.duration_s = duration_s;
  o.duration_s = duration_s;
  o.raw = false;
  o.metadata.subject = "P01";
  o.out_path = dir.file("gait-" + std::to_string(seed) + ".h5");
  const RecordReport r = run_record(o);
  EXPECT_TRUE(r.closed_cleanly) << r.end_reason;
  return {o.out_path, o.source.simulation};
}

class GaitJob : public ::testing::TestWithParam<double> {
 protected:
  test::TempDir dir_;
};

TEST_P(GaitJob, CadenceStrideTimeAndRangeMatchTheSimulatorsTruth) {
  const double speed = GetParam();
  const SimSession s = record_gait(dir_, speed, 45.0, speed < 0.75 ? 5 : 6);
  GaitOptions o;
  o.session_path = s.path;
  const GaitJobResult res = run_gait(o);
  EXPECT_EQ(res.knee_pairs.names[gait::index(Leg::kLeft)], "A1-S0");
  EXPECT_EQ(res.knee_pairs.names[gait::index(Leg::kRight)], "A0-S1");
  EXPECT_FALSE(res.knee_pairs.chosen);
  EXPECT_EQ(res.metadata.subject, "P01");
  std::fputs(format_gait_report(res).c_str(), stdout);

  const sim::MotionModel motion(simulation_config(s.simulation).motion);
  const SessionData data = SessionReader(s.path).read_all();
  const double stride_hz = [&] {  // the simulator's stride frequency, over an hour
    const std::vector<double> c = phase_crossings(motion, 0, 0.0, 3600.0);
    return static_cast<double>(c.size() - 1) / (c.back() - c.front());
  }();
  for (Leg l : gait::kLegs) {
    SCOPED_TRACE(gait::to_string(l));
    const gait::LegReport& leg = res.report.leg(l);
    const std::vector<double> truth =
        phase_crossings(motion, l == Leg::kRight ? 0 : 1, res.from_s, res.to_s);
    // Over the same window (the cadence wanders by a few percent).
    const double true_stride_s =
        (truth.back() - truth.front()) / static_cast<double>(truth.size() - 1);
    // Every swing peak of the window is found (within 30 ms), but for one
    // whose dip the recording's start or end (or its first three n/a frames)
    // cuts: an event needs 0.15 stride on either side.
    const double margin_s = 0.2 * true_stride_s;
    std::size_t found = 0, interior = 0;
    for (double c : truth) {
      const auto it =
          std::min_element(leg.event_times_s.begin(), leg.event_times_s.end(),
                           [&](double a, double b) { return std::abs(a - c) < std::abs(b - c); });
      const bool match = it != leg.event_times_s.end() && std::abs(*it - c) < 0.03;
      found += match ? 1 : 0;
      if (c > res.from_s + margin_s && c < res.to_s - margin_s) {
        ++interior;
        EXPECT_TRUE(match) << "swing peak at " << c << " s";
      }
    }
    EXPECT_EQ(found, leg.event_times_s.size());  // no event but at a swing peak
    EXPECT_GE(found, interior);
    EXPECT_EQ(leg.strides.size() + 1, leg.event_times_s.size());
    EXPECT_EQ(leg.strides_gap, 0);
    EXPECT_EQ(leg.strides_cut, 2);
    EXPECT_NEAR(leg.stride_time_s.mean, true_stride_s, 0.01 * true_stride_s);
    EXPECT_NEAR(leg.stride_time_s.mean, 1.0 / stride_hz, 0.01 / stride_hz);
    EXPECT_NEAR(leg.cadence_steps_per_min, 120.0 * stride_hz, 0.01 * 120.0 * stride_hz);

    // Per stride, the knee pair's range against the reference distances'
    // range over the same stride (the truth). The difference is the
    // uncalibrated ME distance's own error (the analysis of the reference
    // itself reproduces these ranges exactly, see GaitJobOptions).
    const int k = res.knee_pairs.indices[gait::index(l)];
    const std::vector<double>& ref = data.reference_distance_m[static_cast<std::size_t>(k)];
    const gait::PairStrides& knee = leg.knee();
    ASSERT_EQ(knee.range_m.size(), leg.strides.size());
    double worst = 0, sum_err = 0, sum_ref = 0;
    for (std::size_t i = 0; i < leg.strides.size(); ++i) {
      double lo = 1e9, hi = -1e9;
      for (std::size_t f = 0; f < data.time_s.size(); ++f)
        if (data.time_s[f] >= leg.strides[i].start_s && data.time_s[f] < leg.strides[i].end_s)
          lo = std::min(lo, ref[f]), hi = std::max(hi, ref[f]);
      const double err = knee.range_m[i] - (hi - lo);
      worst = std::max(worst, std::abs(err));
      sum_err += err;
      sum_ref += hi - lo;
      EXPECT_NEAR(knee.range_m[i], hi - lo, 0.005) << "stride " << i;
    }
    const double n = static_cast<double>(leg.strides.size());
    std::printf(
        "%.1f m/s %s: stride %.4f s (truth %.4f s over the window, %.4f s nominal), "
        "cadence %.2f steps/min (truth %.2f); knee range %.2f cm (reference %.2f cm), mean error "
        "%+.3f cm, worst %.3f cm\n",
        speed, gait::to_string(l), leg.stride_time_s.mean, true_stride_s, 1.0 / stride_hz,
        leg.cadence_steps_per_min, 120.0 * stride_hz, 100 * knee.range.mean, 100 * sum_ref / n,
        100 * sum_err / n, 100 * worst);
  }
  // The simulated legs are half a stride apart: symmetric steps.
  const double stride = 1.0 / stride_hz;
  EXPECT_NEAR(res.report.step_time_left_to_right_s.mean, 0.5 * stride, 0.02 * stride);
  EXPECT_NEAR(res.report.step_time_right_to_left_s.mean, 0.5 * stride, 0.02 * stride);
  for (const gait::Symmetry& si : res.report.symmetry) {
    if (si.parameter == "stride time" || si.parameter == "cadence") {
      EXPECT_NEAR(si.si_percent, 0.0, 1.0) << si.parameter;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Speeds, GaitJob, ::testing::Values(1.0, 0.5),
                         [](const auto& info) { return info.param < 0.75 ? "Slow" : "Normal"; });

TEST(GaitJobOptions, WindowOverrideReferenceTextAndJson) {
  const test::TempDir dir;
  const SimSession s = record_gait(dir, 1.0, 20.0, 7);
  GaitOptions o;
  o.session_path = s.path;
  o.from_s = 5.0;
  o.to_s = 15.0;
  o.left_pair = "A1-S3";  // the left shank to the left stand: a chosen pair
  const GaitJobResult res = run_gait(o);
  EXPECT_GE(res.from_s, 5.0);
  EXPECT_LE(res.to_s, 15.0);
  EXPECT_NEAR(res.to_s - res.from_s, 10.0, 0.02);
  EXPECT_TRUE(res.knee_pairs.chosen);
  EXPECT_EQ(res.knee_pairs.names[0], "A1-S3");
  EXPECT_EQ(res.knee_pairs.names[1], "A0-S1");
  for (double e : res.report.leg(Leg::kRight).event_times_s) {
    EXPECT_GE(e, 5.0);
    EXPECT_LE(e, 15.0);
  }

  // The reference distances give the same stride times (same motion).
  GaitOptions ref = o;
  ref.reference = true;
  ref.left_pair.clear();
  const GaitJobResult r = run_gait(ref);
  EXPECT_EQ(r.distances, "reference");
  EXPECT_NEAR(r.report.leg(Leg::kRight).stride_time_s.mean,
              res.report.leg(Leg::kRight).stride_time_s.mean, 0.01);
  // On the reference, each stride's range is the reference's own over the
  // stride's frames: the analysis adds nothing (raw frames, no smoothing).
  const SessionData data = SessionReader(s.path).read_all();
  for (Leg l : gait::kLegs) {
    const gait::LegReport& leg = r.report.leg(l);
    const auto& ref_d =
        data.reference_distance_m[static_cast<std::size_t>(r.knee_pairs.indices[gait::index(l)])];
    ASSERT_FALSE(leg.strides.empty());
    for (std::size_t i = 0; i < leg.strides.size(); ++i) {
      double lo = 1e9, hi = -1e9;
      for (std::size_t f = 0; f < data.time_s.size(); ++f)
        if (data.time_s[f] >= leg.strides[i].start_s && data.time_s[f] < leg.strides[i].end_s)
          lo = std::min(lo, ref_d[f]), hi = std::max(hi, ref_d[f]);
      EXPECT_NEAR(leg.knee().range_m[i], hi - lo, 1e-9) << i;
    }
  }

  const std::string text = format_gait_report(r);
  for (const char* needle : {"left", "right", "SI_%", "stride time (s)", "cadence (steps/min)",
                             "knee-pair range of motion (cm)", "A1-S0", "A0-S1", "reference"})
    EXPECT_NE(text.find(needle), std::string::npos) << needle << "\n" << text;

  const nlohmann::json j = nlohmann::json::parse(gait_report_json(r));
  EXPECT_EQ(j["format"], "metrack-gait/1");
  EXPECT_EQ(j["knee_pairs"]["left"], "A1-S0");
  EXPECT_EQ(j["legs"]["right"]["pairs"].size(), 8u);
  EXPECT_EQ(j["legs"]["right"]["pairs"][0]["curve_mean_m"].size(), 101u);
  EXPECT_EQ(j["legs"]["right"]["strides_used"].get<std::size_t>(),
            r.report.leg(Leg::kRight).strides.size());
  EXPECT_NEAR(j["cadence_steps_per_min"].get<double>(), r.report.cadence_steps_per_min, 1e-9);
  EXPECT_EQ(j["metadata"]["subject"], "P01");

  // Refusals name the problem.
  GaitOptions bad = o;
  bad.left_pair = "A7-S0";
  EXPECT_NE(test::error_message([&] { run_gait(bad); }).find("A7-S0"), std::string::npos);
  bad = o;
  bad.from_s = 30.0;
  bad.to_s = 40.0;
  EXPECT_NE(test::error_message([&] { run_gait(bad); }).find("no frames"), std::string::npos);
  bad.from_s = 10.0;
  bad.to_s = 5.0;
  EXPECT_THROW(run_gait(bad), Error);
  bad = o;
  bad.session_path = dir.file("missing.h5");
  EXPECT_NE(test::error_message([&] { run_gait(bad); }).find("missing.h5"), std::string::npos);
}

}  // namespace
}  // namespace metrack::io
