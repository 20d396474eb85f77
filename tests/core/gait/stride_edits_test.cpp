// Stride events edited by hand (core/gait/stride_edits.h): the edits applied give the events
// expected by construction, and gait on an analytic knee signal with one event deleted, moved
// or added has the strides the definition of a stride implies.
#include "core/gait/stride_edits.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/gait/gait_analysis.h"

namespace metrack::gait {
namespace {

using K = StrideEditKind;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string thrown(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(StrideEdits, AppliedInOrderGiveTheExpectedEvents) {
  const std::vector<double> detected = {1.0, 2.0, 3.0, 4.0, 5.0};
  const std::vector<StrideEdit> edits = {{K::kDelete, 3.04, 0.0},  // nearest within 0.1 s
                                         {K::kMove, 4.0, 4.3},
                                         {K::kAdd, 6.0, 0.0},
                                         {K::kAdd, 0.5, 0.0}};
  const EditedEvents e = apply_stride_edits(detected, edits, 0.0, 10.0, "left");
  EXPECT_EQ(e.time_s, (std::vector<double>{0.5, 1.0, 2.0, 4.3, 5.0, 6.0}));
  EXPECT_EQ(e.added, 2);
  EXPECT_EQ(e.deleted, 1);
  EXPECT_EQ(e.moved, 1);
  EXPECT_EQ(e.applied(), 4);
  EXPECT_TRUE(e.not_applied.empty());
}

TEST(StrideEdits, LaterEditsActOnEarlierOnes) {
  // Add an event, move it, delete it: the detector's events come back.
  const std::vector<double> detected = {1.0, 2.0};
  const std::vector<StrideEdit> edits = {
      {K::kAdd, 1.5, 0.0}, {K::kMove, 1.5, 1.6}, {K::kDelete, 1.6, 0.0}};
  const EditedEvents e = apply_stride_edits(detected, edits, 0.0, 3.0, "right");
  EXPECT_EQ(e.time_s, detected);
  EXPECT_EQ(e.applied(), 3);
}

TEST(StrideEdits, AnEditThatFindsNoEventOrClashesIsLeftOutAndSaysSo) {
  const std::vector<double> detected = {1.0, 2.0, 3.0};
  const std::vector<StrideEdit> edits = {{K::kDelete, 2.5, 0.0},   // no event near 2.5 s
                                         {K::kAdd, 2.05, 0.0},     // 0.05 s from 2.0
                                         {K::kMove, 1.0, 2.95}};   // onto 3.0
  const EditedEvents e = apply_stride_edits(detected, edits, 0.0, 4.0, "left");
  EXPECT_EQ(e.time_s, detected);  // unchanged: the moved event stays where it was
  EXPECT_EQ(e.applied(), 0);
  ASSERT_EQ(e.not_applied.size(), 3u);
  EXPECT_NE(e.not_applied[0].find("delete left event at 2.500 s: no event within 0.100 s"),
            std::string::npos)
      << e.not_applied[0];
  EXPECT_NE(e.not_applied[1].find("of the event at 2.000 s"), std::string::npos);
  EXPECT_NE(e.not_applied[2].find("move left event at 1.000 s to 2.950 s"), std::string::npos);
}

TEST(StrideEdits, OnlyThePartAnalysedIsEdited) {
  // Analysing 2..6 s of a session: an edit outside belongs to another part.
  const std::vector<double> detected = {2.5, 3.5, 4.5, 5.5};
  const std::vector<StrideEdit> edits = {{K::kDelete, 1.0, 0.0},  // outside: skipped, no warning
                                         {K::kAdd, 7.0, 0.0},
                                         {K::kMove, 5.5, 6.5},    // out of the part: a delete
                                         {K::kMove, 1.5, 2.0}};   // into it: an add
  const EditedEvents e = apply_stride_edits(detected, edits, 2.0, 6.0, "left");
  EXPECT_EQ(e.time_s, (std::vector<double>{2.0, 2.5, 3.5, 4.5}));
  EXPECT_EQ(e.added, 1);
  EXPECT_EQ(e.deleted, 1);
  EXPECT_EQ(e.moved, 0);
  EXPECT_TRUE(e.not_applied.empty());
}

TEST(StrideEdits, BadEditsAreRefusedWithTheValue) {
  EXPECT_NE(thrown([] { check_stride_edit({K::kAdd, kNaN, 0.0}, 0.0, 10.0); })
                .find("not a number"),
            std::string::npos);
  EXPECT_NE(thrown([] { check_stride_edit({K::kAdd, 12.5, 0.0}, 0.0, 10.0); })
                .find("12.500 s is outside the session (0.000 s to 10.000 s)"),
            std::string::npos);
  EXPECT_NE(thrown([] { check_stride_edit({K::kMove, 5.0, INFINITY}, 0.0, 10.0); })
                .find("new time is not a number"),
            std::string::npos);
  EXPECT_NE(thrown([] { check_stride_edit({K::kMove, 5.0, -1.0}, 0.0, 10.0); })
                .find("new time -1.000 s is outside"),
            std::string::npos);
  EXPECT_NO_THROW(check_stride_edit({K::kMove, 0.0, 10.0}, 0.0, 10.0));
  EXPECT_NE(thrown([] { leg_from_string("middle"); }).find("\"middle\" is neither left nor right"),
            std::string::npos);
  EXPECT_NE(thrown([] { stride_edit_kind_from_string("shift"); }).find("\"shift\""),
            std::string::npos);
  EXPECT_EQ(leg_from_string("right"), Leg::kRight);
  EXPECT_EQ(stride_edit_kind_from_string("move"), K::kMove);
}

// ---- gait with edited events, on an analytic knee signal whose events are known.

constexpr double kFrameS = 512.0 / 48000.0;
constexpr double kPeriodS = 1.1;

double bump(double phase, double c, double w) {
  double d = phase - c;
  d -= std::round(d);
  return std::exp(-(d * d) / (w * w));
}

// The knee-pair distance of gait_analysis_test.cpp: swing dip at phase 0.72 (its minimum,
// the event), so the k-th event is at (0.72 + k) x period.
double knee(double t, double phase0) {
  const double ph = t / kPeriodS + phase0;
  return 0.32 - 0.045 * bump(ph, 0.72, 0.12) - 0.01 * bump(ph, 1.13, 0.07);
}

GaitInput walk(double duration_s) {
  GaitInput in;
  for (double t = 0.5 * kFrameS; t < duration_s; t += kFrameS) in.time_s.push_back(t);
  std::vector<double> l, r;
  for (double t : in.time_s) {
    l.push_back(knee(t, 0.0));
    r.push_back(knee(t, 0.5));
  }
  in.pairs = {{"A1-S0", l}, {"A0-S1", r}};
  in.knee_pair = {0, 1};
  return in;
}

double event_time(int k) {
  return (0.72 + k) * kPeriodS;
}

TEST(GaitWithStrideEdits, NoEditsGiveTheDetectorsEvents) {
  const GaitReport g = analyze_gait(walk(30.0));
  const LegReport& L = g.leg(Leg::kLeft);
  EXPECT_EQ(L.event_times_s, L.detected_event_times_s);
  EXPECT_EQ(g.events_edited(), 0);
  // 27 events at (0.72 + k) 1.1 s within 30 s: 26 strides.
  ASSERT_EQ(L.event_times_s.size(), 27u);
  EXPECT_NEAR(L.event_times_s[10], event_time(10), 2e-3);
  EXPECT_EQ(L.strides.size(), 26u);
}

TEST(GaitWithStrideEdits, DeletingAnEventLeavesOutTheTwoStridesAroundIt) {
  GaitInput in = walk(30.0);
  in.edits[index(Leg::kLeft)] = {{K::kDelete, event_time(10), 0.0}};
  const GaitReport g = analyze_gait(in);
  const LegReport& L = g.leg(Leg::kLeft);
  EXPECT_EQ(L.events_deleted, 1);
  EXPECT_EQ(g.events_edited(), 1);
  ASSERT_EQ(L.event_times_s.size(), 26u);
  // Events 9 and 11 are now neighbours: 2.2 s apart, twice the local period, so that
  // interval is left out as an event lost; the other 24 strides stay.
  EXPECT_EQ(L.strides.size(), 24u);
  EXPECT_EQ(L.strides_gap, 1);
  for (const Stride& s : L.strides) EXPECT_FALSE(s.start_s < event_time(10) && s.end_s > event_time(10));
  // The right leg is untouched.
  EXPECT_EQ(g.leg(Leg::kRight).strides.size(), analyze_gait(walk(30.0)).leg(Leg::kRight).strides.size());
  EXPECT_EQ(g.leg(Leg::kRight).events_deleted, 0);
}

TEST(GaitWithStrideEdits, MovingAnEventLengthensOneStrideAndShortensTheNext) {
  constexpr double kShiftS = 0.15;
  GaitInput in = walk(30.0);
  in.edits[index(Leg::kLeft)] = {{K::kMove, event_time(10), event_time(10) + kShiftS}};
  const GaitReport g = analyze_gait(in);
  const LegReport& L = g.leg(Leg::kLeft);
  EXPECT_EQ(L.events_moved, 1);
  ASSERT_EQ(L.strides.size(), 26u);
  // Stride 9 (events 9 -> 10) is 1.1 + 0.15 s, stride 10 is 1.1 - 0.15 s.
  EXPECT_NEAR(L.strides[9].duration_s(), kPeriodS + kShiftS, 2e-3);
  EXPECT_NEAR(L.strides[10].duration_s(), kPeriodS - kShiftS, 2e-3);
  EXPECT_NEAR(L.strides[10].start_s, event_time(10) + kShiftS, 1e-12);
  // The mean is that of the same span; the SD grows from ~0 to sqrt(2 x 0.15^2 / 25).
  EXPECT_NEAR(L.stride_time_s.mean, kPeriodS, 1e-3);
  EXPECT_NEAR(L.stride_time_s.sd, std::sqrt(2 * kShiftS * kShiftS / 25.0), 2e-3);
}

TEST(GaitWithStrideEdits, AddingAnEventMidStrideSplitsItIntoTwoLeftOut) {
  GaitInput in = walk(30.0);
  in.edits[index(Leg::kLeft)] = {{K::kAdd, event_time(10) + 0.5 * kPeriodS, 0.0}};
  const GaitReport g = analyze_gait(in);
  const LegReport& L = g.leg(Leg::kLeft);
  EXPECT_EQ(L.events_added, 1);
  ASSERT_EQ(L.event_times_s.size(), 28u);
  // Two half strides of 0.55 s, below 0.6 local periods: both left out.
  EXPECT_EQ(L.strides.size(), 25u);
  EXPECT_EQ(L.strides_gap, 2);
}

TEST(GaitWithStrideEdits, AnUnappliedEditIsAWarning) {
  GaitInput in = walk(30.0);
  in.edits[index(Leg::kRight)] = {{K::kDelete, 0.1, 0.0}};
  const GaitReport g = analyze_gait(in);
  EXPECT_EQ(g.events_edited(), 0);
  bool found = false;
  for (const std::string& w : g.warnings)
    found = found || w.find("stride event edit not applied: delete right event at 0.100 s") !=
                         std::string::npos;
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace metrack::gait
