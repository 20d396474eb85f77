// Stride event edits kept beside a session (io/review/stride_edits.h): they read back as
// written, in order; the session's bytes never change; a bad edit, a sidecar of another
// recording and a damaged one are refused by name; and `metrack gait` (run_gait) on a
// simulated walk applies them: one event deleted or moved changes the strides as the
// simulator's own stride phase (its truth) says it must.
#include "io/review/stride_edits.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/sim/motion.h"
#include "io/jobs/gait.h"
#include "io/session_h5/session_reader.h"
#include "io/simulate_options.h"
#include "tests/support/files.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using gait::Leg;
using K = gait::StrideEditKind;
namespace fs = std::filesystem;

std::string thrown(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

StoredStrideEdit edit(Leg leg, K kind, double t, double to = 0.0) {
  StoredStrideEdit e;
  e.leg = leg;
  e.edit = {kind, t, to};
  e.author = "ab";
  return e;
}

TEST(StrideEditsFile, RoundTripBesideTheSessionWhichStaysAsRecorded) {
  const test::TempDir dir;
  const std::string s = dir.file("walk.h5");
  test::record_sim_session({.path = s, .seconds = 3.0});
  const SessionReader reader(s);
  const std::string created = reader.created_utc();
  const std::string before = test::file_bytes(s);
  EXPECT_TRUE(read_stride_edits(s, created).empty());  // an old session: no sidecar, no edits
  const auto [t0, t1] = session_time_span(reader);
  EXPECT_LT(t0, 0.1);
  EXPECT_NEAR(t1, 3.0, 0.1);

  const auto a = append_stride_edits(
      s, created, {edit(Leg::kLeft, K::kDelete, 1.25), edit(Leg::kRight, K::kMove, 2.0, 2.125)},
      t0, t1);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_FALSE(a[0].created_utc.empty());
  const auto b = append_stride_edits(s, created, {edit(Leg::kRight, K::kAdd, 0.5)}, t0, t1);
  EXPECT_EQ(stride_edits_path(s), s + ".stride-edits.json");
  const auto back = read_stride_edits(s, created);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0], a[0]);
  EXPECT_EQ(back[1], a[1]);
  EXPECT_EQ(back[2], b[0]);
  EXPECT_EQ(back[1].edit.to_s, 2.125);
  const auto by_leg = stride_edits_by_leg(back);
  EXPECT_EQ(by_leg[gait::index(Leg::kLeft)], (std::vector<gait::StrideEdit>{{K::kDelete, 1.25, 0}}));
  EXPECT_EQ(by_leg[gait::index(Leg::kRight)],
            (std::vector<gait::StrideEdit>{{K::kMove, 2.0, 2.125}, {K::kAdd, 0.5, 0}}));

  // Undo takes edits off the end.
  const auto taken = remove_last_stride_edits(s, created, 1);
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0], b[0]);
  EXPECT_EQ(read_stride_edits(s, created).size(), 2u);

  // Bad edits: refused with the value, the sidecar as it was.
  const std::string sidecar = test::file_bytes(stride_edits_path(s));
  EXPECT_NE(thrown([&] {
              append_stride_edits(s, created, {edit(Leg::kLeft, K::kAdd, t1 + 5.0)}, t0, t1);
            }).find("is outside the session"),
            std::string::npos);
  EXPECT_NE(thrown([&] {
              append_stride_edits(s, created, {edit(Leg::kLeft, K::kAdd, 1.0),
                                               edit(Leg::kRight, K::kMove, 1.0, std::nan(""))},
                                  t0, t1);
            }).find("right leg: stride event edit: the new time is not a number"),
            std::string::npos);
  EXPECT_EQ(test::file_bytes(stride_edits_path(s)), sidecar);
  // The recording itself never changed, and nothing but the sidecar lies beside it.
  EXPECT_EQ(test::file_bytes(s), before);
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 2);
}

TEST(StrideEditsFile, ADamagedSidecarOrOneOfAnotherRecordingIsRefusedByName) {
  const test::TempDir dir;
  const std::string s = dir.file("walk.h5");
  test::record_sim_session({.path = s, .seconds = 2.0});
  const std::string created = SessionReader(s).created_utc();
  const std::string path = stride_edits_path(s);
  const auto write = [&](const std::string& leg, const std::string& kind, const std::string& t,
                         const std::string& utc) {
    std::ofstream(path) << R"({"format": "metrack-stride-edits/1", "session": {"file": "walk.h5",
      "created_utc": ")" + utc + R"("}, "edits": [{"leg": ")" + leg + R"(", "edit": ")" +
                               kind + R"(", "time_s": )" + t + R"(, "to_s": 1.0}]})";
  };
  write("left", "move", "0.5", created);
  ASSERT_EQ(read_stride_edits(s, created).size(), 1u);
  write("middle", "delete", "0.5", created);
  std::string m = thrown([&] { read_stride_edits(s, created); });
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("edits[0].leg"), std::string::npos) << m;
  EXPECT_NE(m.find("\"middle\""), std::string::npos) << m;
  write("left", "shift", "0.5", created);
  EXPECT_NE(thrown([&] { read_stride_edits(s, created); }).find("edits[0].edit"),
            std::string::npos);
  write("left", "add", "null", created);  // JSON has no NaN: a time that is no number
  EXPECT_NE(thrown([&] { read_stride_edits(s, created); }).find("time_s"), std::string::npos);
  write("left", "add", "-1e9", created);
  EXPECT_NE(thrown([&] { read_stride_edits(s, created); }).find("edits[0].time_s"),
            std::string::npos);
  write("left", "add", "0.5", "2020-01-01T00:00:00Z");
  m = thrown([&] { read_stride_edits(s, created); });
  EXPECT_NE(m.find("another recording"), std::string::npos) << m;
  // Nor is one appended to.
  const std::string other = test::file_bytes(path);
  EXPECT_NE(thrown([&] {
              append_stride_edits(s, created, {edit(Leg::kLeft, K::kAdd, 1.0)}, 0.0, 2.0);
            }).find("another recording"),
            std::string::npos);
  EXPECT_EQ(test::file_bytes(path), other);
}

// The simulator's stride events: where `leg`'s stride phase passes the swing-phase knee
// flexion peak (motion.cpp: phase 0.72), within [t0, t1].
std::vector<double> true_events(const sim::MotionModel& m, int leg, double t0, double t1) {
  std::vector<double> out;
  const double dt = 0.001;
  const auto rel = [&](double t) {
    const double d = m.stride_phase(t, leg) - 0.72;
    return d - std::floor(d);
  };
  for (double t = t0; t + dt <= t1; t += dt) {
    const double a = rel(t), b = rel(t + dt);
    if (b < a) out.push_back(t + (1.0 - a) / (1.0 - a + b) * dt);
  }
  return out;
}

TEST(StrideEditsGait, DeletingOrMovingOneEventChangesTheStridesAsTheTruthSays) {
  const test::TempDir dir;
  const std::string s = dir.file("walk.h5");
  constexpr double kSeconds = 20.0;
  test::record_sim_session({.path = s, .seconds = kSeconds});
  SimulateOptions sim;  // as record_sim_session simulates
  sim.scenario = "gait";
  sim.seed = 1;
  sim.duration_s = 3600.0;
  const sim::MotionModel motion(simulation_config(sim).motion);

  GaitOptions o;
  o.session_path = s;
  const GaitJobResult plain = run_gait(o);
  EXPECT_EQ(plain.report.events_edited(), 0);
  const gait::LegReport& L0 = plain.report.leg(Leg::kLeft);
  // The left leg is the simulator's leg 1 (gait_job_test.cpp).
  const std::vector<double> truth = true_events(motion, 1, plain.from_s, plain.to_s);
  ASSERT_GE(truth.size(), 12u);
  const double c = truth[truth.size() / 2];  // an interior swing peak
  const auto near_c = std::min_element(L0.event_times_s.begin(), L0.event_times_s.end(),
                                       [&](double a, double b) {
                                         return std::abs(a - c) < std::abs(b - c);
                                       });
  ASSERT_LT(std::abs(*near_c - c), 0.03);
  const auto k = static_cast<std::size_t>(near_c - L0.event_times_s.begin());
  ASSERT_GT(k, 0u);
  ASSERT_LT(k + 1, L0.event_times_s.size());

  // Deleted (at the truth's time: the nearest event within 0.1 s is the one).
  const auto [t0, t1] = session_time_span(SessionReader(s));
  const std::string created = SessionReader(s).created_utc();
  append_stride_edits(s, created, {edit(Leg::kLeft, K::kDelete, c)}, t0, t1);
  const GaitJobResult del = run_gait(o);
  const gait::LegReport& L1 = del.report.leg(Leg::kLeft);
  EXPECT_EQ(del.report.events_edited(), 1);
  EXPECT_EQ(L1.events_deleted, 1);
  EXPECT_EQ(L1.detected_event_times_s, L0.event_times_s);
  ASSERT_EQ(L1.event_times_s.size() + 1, L0.event_times_s.size());
  EXPECT_EQ(std::find(L1.event_times_s.begin(), L1.event_times_s.end(), *near_c),
            L1.event_times_s.end());
  // The two strides around it become one double-length interval, left out as a lost event.
  EXPECT_EQ(L1.strides.size() + 2, L0.strides.size());
  EXPECT_EQ(L1.strides_gap, L0.strides_gap + 1);
  // The right leg is as detected.
  EXPECT_EQ(del.report.leg(Leg::kRight).event_times_s,
            plain.report.leg(Leg::kRight).event_times_s);
  // Every output says so: the table, the JSON, the gait CSV's row, the BIDS events.
  EXPECT_NE(format_gait_report(del).find("stride events edited by hand: 1 (left: 1 deleted)"),
            std::string::npos);
  const auto doc = nlohmann::json::parse(gait_report_json(del));
  EXPECT_EQ(doc["stride_events_edited"]["applied"], 1);
  EXPECT_EQ(doc["stride_events_edited"]["file"], stride_edits_path(s));
  EXPECT_EQ(doc["legs"]["left"]["events_deleted"], 1);
  bool row = false;
  for (const auto& r : gait_parameter_table(del).rows)
    if (r[0] == "stride events edited by hand") row = r[2] == "1" && r[3] == "0";
  EXPECT_TRUE(row);
  EXPECT_EQ(gait_stride_events(del).size() + 1, gait_stride_events(plain).size());
  // Without the edits (`metrack gait --detected`): the detector's events.
  GaitOptions detected = o;
  detected.stride_edits.emplace();
  EXPECT_EQ(run_gait(detected).report.leg(Leg::kLeft).event_times_s, L0.event_times_s);

  // Moved instead: 0.15 s later. The stride ending there lengthens, the next shortens,
  // each by 0.15 s against the simulator's own intervals.
  remove_last_stride_edits(s, created, 1);
  constexpr double kShiftS = 0.15;
  append_stride_edits(s, created, {edit(Leg::kLeft, K::kMove, c, c + kShiftS)}, t0, t1);
  const GaitJobResult mv = run_gait(o);
  const gait::LegReport& L2 = mv.report.leg(Leg::kLeft);
  EXPECT_EQ(L2.events_moved, 1);
  ASSERT_EQ(L2.strides.size(), L0.strides.size());
  const auto j = static_cast<std::size_t>(std::find(truth.begin(), truth.end(), c) - truth.begin());
  bool seen = false;
  for (std::size_t i = 0; i < L2.strides.size(); ++i) {
    if (std::abs(L2.strides[i].end_s - (c + kShiftS)) < 1e-9) {
      seen = true;
      EXPECT_NEAR(L2.strides[i].duration_s(), truth[j] - truth[j - 1] + kShiftS, 0.03);
      ASSERT_LT(i + 1, L2.strides.size());
      EXPECT_NEAR(L2.strides[i + 1].duration_s(), truth[j + 1] - truth[j] - kShiftS, 0.03);
      EXPECT_NEAR(L2.strides[i].duration_s() + L2.strides[i + 1].duration_s(),
                  L0.strides[i].duration_s() + L0.strides[i + 1].duration_s(), 1e-9);
    }
  }
  EXPECT_TRUE(seen);
  EXPECT_NE(std::find(L2.event_times_s.begin(), L2.event_times_s.end(), c + kShiftS),
            L2.event_times_s.end());
}

}  // namespace
}  // namespace metrack::io
