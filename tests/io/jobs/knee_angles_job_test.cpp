// `metrack gait --static`: knee angles of simulated treadmill sessions against
// the simulator's knee model (its truth, MotionModel::knee_flexion_rad),
// referred to a static trial recorded on the same simulated subject standing
// still; and the static trial's checks (task, subject, rig).
//
// The pose needs characterized sensors (absolute signs, core/pose.h): the
// simulated rig carries its true carrier phases (rig_phases). Hardware with
// noise only: with the default imperfections the uncalibrated pose is biased
// by more than the acceptance allows (docs/results/knee-angles.md), which no
// calibration corrects yet (it trains distances only).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/sim/motion.h"
#include "core/units.h"
#include "io/jobs/gait.h"
#include "io/jobs/record.h"
#include "io/jobs/simulate.h"
#include "io/rig_json.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using gait::Leg;

// The acceptance of the knee angles (docs/dev/knee-angles.md#accuracy).
constexpr double kFlexionRmsTolDeg = 3.0;
constexpr double kRangeTolDeg = 3.0;

struct SimSession {
  std::string path;
  SimulateOptions simulation;
};

SimSession record(const test::TempDir& dir, const std::string& scenario, const std::string& task,
                  const std::string& subject, double duration_s, std::uint64_t seed,
                  const std::string& estimator = {},
                  const std::string& imperfections = "noise-only") {
  RecordOptions o;
  o.source.kind = SourceKind::kSimulated;
  o.source.fast = true;
  o.source.simulation.scenario = scenario;
  o.source.simulation.seed = seed;
  o.source.simulation.duration_s = duration_s;
  o.source.simulation.rig_phases = true;
  o.source.simulation.imperfections = imperfections;
  o.duration_s = duration_s;
  o.raw = false;
  o.estimator = estimator;
  o.metadata.subject = subject;
  o.metadata.task = task;
  o.out_path = dir.file(scenario + "-" + task + "-" + subject + "-" + std::to_string(seed) + "-" +
                        estimator + ".h5");
  const RecordReport r = run_record(o);
  EXPECT_TRUE(r.closed_cleanly) << r.end_reason;
  return {o.out_path, o.source.simulation};
}

class KneeAnglesJob : public ::testing::TestWithParam<std::string> {
 protected:
  test::TempDir dir_;
};

TEST_P(KneeAnglesJob, FlexionMatchesTheSimulatorsKneeModel) {
  const std::string estimator = GetParam();
  // One seed for both: it draws the simulated subject and how its nodes are
  // mounted, which a static trial of the same subject shares.
  const std::uint64_t seed = 11;
  const SimSession still = record(dir_, "stand", "static", "P01", 5.0, seed, estimator);
  const SimSession walk = record(dir_, "gait", "walk", "P01", 30.0, seed, estimator);
  GaitOptions o;
  o.session_path = walk.path;
  o.static_path = still.path;
  const GaitJobResult res = run_gait(o);
  std::fputs(format_gait_report(res).c_str(), stdout);
  ASSERT_TRUE(res.has_knee_angles());
  for (const std::string& w : res.report.warnings)
    EXPECT_EQ(w.find("static trial"), std::string::npos) << w;
  EXPECT_EQ(res.static_trial->path, still.path);

  const sim::MotionModel motion(simulation_config(walk.simulation).motion);
  const gait::KneeAngleReport& ka = res.knee_angles;
  for (const Leg l : gait::kLegs) {
    SCOPED_TRACE(gait::to_string(l));
    const int sim_leg = l == Leg::kRight ? 0 : 1;
    const gait::LegKneeAngles& leg = ka.leg(l);
    // Standing still: the pose's noise only, no warning.
    EXPECT_LT(leg.neutral_spread_deg, kStaticSpreadWarnDeg);
    const std::vector<gait::Stride>& strides = res.report.leg(l).strides;
    ASSERT_GE(strides.size(), 20u);
    std::vector<double> truth(ka.time_s.size());
    for (std::size_t f = 0; f < truth.size(); ++f)
      truth[f] = rad_to_deg(motion.knee_flexion_rad(ka.time_s[f], sim_leg));
    const gait::AngleStrides true_strides = gait::summarize_angle(ka.time_s, truth, strides);
    double worst_rms = 0.0, ss_all = 0.0;
    int n_all = 0;
    for (std::size_t s = 0; s < strides.size(); ++s) {
      double ss = 0.0;
      int n = 0;
      for (std::size_t f = 0; f < truth.size(); ++f) {
        if (ka.time_s[f] < strides[s].start_s || ka.time_s[f] >= strides[s].end_s) continue;
        ASSERT_TRUE(std::isfinite(leg.flexion_deg[f])) << "frame " << f;
        const double e = leg.flexion_deg[f] - truth[f];
        ss += e * e;
        ++n;
      }
      ASSERT_GT(n, 50);
      worst_rms = std::max(worst_rms, std::sqrt(ss / n));
      ss_all += ss;
      n_all += n;
    }
    std::printf(
        "%s %s: flexion RMS error %.2f deg over all strides, worst stride %.2f deg; "
        "range %.2f deg, true %.2f deg\n",
        estimator.empty() ? "default" : estimator.c_str(), gait::to_string(l),
        std::sqrt(ss_all / n_all), worst_rms, leg.flexion.range.mean, true_strides.range.mean);
    // The RMS of every stride, not only over all of them.
    EXPECT_LT(worst_rms, kFlexionRmsTolDeg);
    EXPECT_NEAR(leg.flexion.range.mean, true_strides.range.mean, kRangeTolDeg);
    EXPECT_GT(true_strides.range.mean, 40.0);  // a real swing, not a flat curve
    for (int k = 0; k < gait::kCurvePoints; ++k)
      EXPECT_NEAR(leg.flexion.curve_mean_deg[k], true_strides.curve_mean_deg[k], kFlexionRmsTolDeg)
          << k << " %";
  }

  // The JSON holds the curves and ranges of motion; the gait CSV's table the
  // flexion range per leg.
  const nlohmann::json j = nlohmann::json::parse(gait_report_json(res));
  const auto& jr = j.at("knee_angles").at("legs").at("right").at("flexion");
  EXPECT_EQ(jr.at("curve_mean_deg").size(), static_cast<std::size_t>(gait::kCurvePoints));
  EXPECT_DOUBLE_EQ(jr.at("range_deg").at("mean").get<double>(),
                   ka.leg(Leg::kRight).flexion.range.mean);
  EXPECT_EQ(j.at("knee_angles").at("static_trial").at("path"), still.path);
  bool row = false;
  for (const auto& r : gait_parameter_table(res).rows)
    row = row || (r[0] == "knee flexion range of motion" && r[1] == "deg");
  EXPECT_TRUE(row);
}

INSTANTIATE_TEST_SUITE_P(Estimators, KneeAnglesJob, ::testing::Values("", "precise"),
                         [](const auto& info) {
                           return info.param.empty() ? std::string("default") : info.param;
                         });

class StaticTrialChecks : public ::testing::Test {
 protected:
  test::TempDir dir_;
};

TEST_F(StaticTrialChecks, RefusesAnotherTaskSubjectOrRig) {
  const SimSession walk = record(dir_, "gait", "walk", "P01", 4.0, 3);
  const SimSession other = record(dir_, "stand", "static", "P02", 2.0, 3);
  const SimSession still = record(dir_, "stand", "static", "P01", 2.0, 3);
  GaitOptions o;
  o.session_path = walk.path;
  const auto message = [&](const std::string& static_path) {
    o.static_path = static_path;
    try {
      (void)run_gait(o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(walk.path).find("its task is \"walk\", not \"static\""), std::string::npos)
      << message(walk.path);
  EXPECT_NE(message(other.path).find("subject \"P02\""), std::string::npos) << message(other.path);
  EXPECT_TRUE(message(still.path).empty()) << message(still.path);

  // Another rig: the walk's rig under another rig_id (rig.h: part of the
  // fingerprint).
  const SessionReader reader(walk.path);
  Rig rig = parse_rig(reader.layout().rig_json, "walk");
  gait::KneePairs kp = gait::knee_pairs_from_placements(rig);
  rig.rig_id = "lab 2 treadmill rig";
  try {
    (void)read_static_trial(still.path, rig, reader.metadata(), walk.path, kp);
    ADD_FAILURE() << "another rig's static trial was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("another rig"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace metrack::io
