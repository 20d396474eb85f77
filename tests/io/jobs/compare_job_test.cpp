// `metrack compare` (io/jobs/compare.h) on simulated treadmill sessions of
// one subject at two known speeds: the stride-time and cadence differences
// have the sign and size of the simulator's truth (its stride phase); a
// session of another subject or on another rig is refused naming it.
#include "io/jobs/compare.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/sim/motion.h"
#include "io/jobs/record.h"
#include "io/jobs/simulate.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

// The simulator's mean stride time over [t0, t1]: the time between its
// stride phase's wraps of leg 0.
double true_stride_s(const SimulateOptions& sim, double t0, double t1) {
  const sim::MotionModel m(simulation_config(sim).motion);
  std::vector<double> wraps;
  const double dt = 0.001;
  for (double t = t0; t + dt <= t1; t += dt)
    if (m.stride_phase(t + dt, 0) < m.stride_phase(t, 0)) wraps.push_back(t);
  return (wraps.back() - wraps.front()) / static_cast<double>(wraps.size() - 1);
}

struct Visit {
  std::string path;
  SimulateOptions sim;
};

Visit record(const test::TempDir& dir, const std::string& name, double speed,
             const std::string& subject, std::uint64_t rig_seed = 1) {
  RecordOptions o;
  o.source.kind = SourceKind::kSimulated;
  o.source.fast = true;
  o.source.simulation.scenario = "gait";
  o.source.simulation.speed_m_per_s = speed;
  o.source.simulation.seed = 3;
  o.source.simulation.rig_seed = rig_seed;
  o.source.simulation.duration_s = 40.0;
  o.duration_s = 40.0;
  o.raw = false;
  o.metadata.subject = subject;
  o.metadata.task = "walk " + std::to_string(speed) + " m/s";
  o.out_path = dir.file(name);
  const RecordReport r = run_record(o);
  EXPECT_TRUE(r.closed_cleanly) << r.end_reason;
  return {o.out_path, o.source.simulation};
}

class CompareJob : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    slow_ = new Visit(record(*dir_, "slow.h5", 0.8, "P01"));
    fast_ = new Visit(record(*dir_, "fast.h5", 1.3, "P01"));
  }
  static void TearDownTestSuite() {
    delete slow_;
    delete fast_;
    delete dir_;
  }
  static test::TempDir* dir_;
  static Visit *slow_, *fast_;
};
test::TempDir* CompareJob::dir_ = nullptr;
Visit* CompareJob::slow_ = nullptr;
Visit* CompareJob::fast_ = nullptr;

const CompareRow& row(const CompareResult& r, const std::string& parameter) {
  for (const CompareRow& x : r.rows)
    if (x.parameter == parameter) return x;
  throw Error("no row " + parameter);
}

TEST_F(CompareJob, DifferencesHaveTheSignAndSizeOfTheSimulatorsTruth) {
  const CompareResult r = run_compare({.session_paths = {slow_->path, fast_->path}});
  ASSERT_EQ(r.visits.size(), 2u);
  EXPECT_EQ(r.subject, "P01");
  const GaitJobResult& a = r.visits[0].gait;
  const GaitJobResult& b = r.visits[1].gait;
  const double truth_a = true_stride_s(slow_->sim, a.from_s, a.to_s);
  const double truth_b = true_stride_s(fast_->sim, b.from_s, b.to_s);
  // Faster walking, shorter strides: the simulator's truth says by how much.
  ASSERT_LT(truth_b, truth_a - 0.05);
  const CompareRow& stride = row(r, "stride time");
  for (const auto& d : {stride.diff_left, stride.diff_right}) {
    ASSERT_EQ(d.size(), 2u);
    EXPECT_DOUBLE_EQ(d[0], 0.0);
    EXPECT_LT(d[1], 0.0);
    EXPECT_NEAR(d[1], truth_b - truth_a, 0.02 * truth_a);
  }
  const CompareRow& cadence = row(r, "cadence, both legs");
  EXPECT_NEAR(cadence.diff_left[1], 120.0 / truth_b - 120.0 / truth_a,
              0.02 * 120.0 / truth_b);
  EXPECT_GT(cadence.diff_left[1], 0.0);
  // No MDC in the built-in bands: nothing is called a real change.
  EXPECT_FALSE(stride.mdc.has_value());
  EXPECT_FALSE(stride.exceeds_left[1]);
  // The band: the default's stride time 1.10 +- 0.07 s.
  ASSERT_TRUE(stride.band.has_value());
  EXPECT_EQ(stride.left_mark[0], gait::mark_value(1.03, 1.17, stride.left[0]));
  EXPECT_EQ(stride.right_mark[1], gait::mark_value(1.03, 1.17, stride.right[1]));
  EXPECT_FALSE(row(r, "knee-pair range of motion").band.has_value());
  // Curves per visit and leg, the knee pairs' distance at 101 points.
  ASSERT_EQ(r.curves.size(), 4u);
  for (const CompareCurve& c : r.curves) {
    EXPECT_EQ(c.quantity, "knee-pair distance");
    EXPECT_EQ(c.mean.size(), static_cast<std::size_t>(gait::kCurvePoints));
  }
  // The table: one line per leg (cadence of both legs once), 2 visits + 1 difference.
  ASSERT_FALSE(r.table.rows.empty());
  EXPECT_EQ(r.table.header.size(), 3u + 2u + 1u + 1u);
  for (const auto& line : r.table.rows) {
    if (line[0] != "stride time") continue;
    EXPECT_EQ(line[3].substr(0, 5), gait_display_number(line[2] == "left" ? stride.left[0] : stride.right[0], "s"));
    EXPECT_NE(line[5].find("(no MDC)"), std::string::npos) << line[5];
    EXPECT_EQ(line[6], "1.030 to 1.170");
  }
  // The JSON holds the same numbers.
  const auto doc = nlohmann::json::parse(compare_json(r));
  EXPECT_EQ(doc["format"], "metrack-compare/1");
  for (const auto& p : doc["parameters"])
    if (p["parameter"] == "stride time") {
      EXPECT_DOUBLE_EQ(p["diff_left"][1].get<double>(), stride.diff_left[1]);
      EXPECT_TRUE(p["mdc"].is_null());
    }
  std::fputs(format_compare(r).c_str(), stdout);
}

TEST_F(CompareJob, RefusesAnotherSubjectAnotherRigAndTheSameSessionTwice) {
  const Visit other = record(*dir_, "other.h5", 1.0, "P02");
  try {
    (void)run_compare({.session_paths = {slow_->path, other.path}});
    FAIL();
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(other.path), std::string::npos) << w;
    EXPECT_NE(w.find("\"P02\""), std::string::npos) << w;
    EXPECT_NE(w.find("\"P01\""), std::string::npos) << w;
  }
  const Visit rig2 = record(*dir_, "rig2.h5", 1.0, "P01", 2);
  try {
    (void)run_compare({.session_paths = {slow_->path, rig2.path}});
    FAIL();
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(rig2.path), std::string::npos) << w;
    EXPECT_NE(w.find("one rig"), std::string::npos) << w;
  }
  EXPECT_THROW((void)run_compare({.session_paths = {slow_->path, slow_->path}}), Error);
  EXPECT_THROW((void)run_compare({.session_paths = {slow_->path}}), Error);
  EXPECT_THROW((void)run_compare({.session_paths = {slow_->path, fast_->path}, .band = "x"}),
               Error);
}

}  // namespace
}  // namespace metrack::io
