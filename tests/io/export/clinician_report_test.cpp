// The clinician report's data (issue 12, io/export/clinician_report.h) on a
// recorded simulated gait session: the gait rows are the gait CSV's strings,
// the cadence is the simulator's own (its stride phase, not the analysis), the
// valid shares equal a count of the session's reasons, the header is the
// metadata given when recording; dropped frames and coil alarms are counted
// on a copy of the session with rows doctored in known places; bad sessions
// are refused by name.
#include "io/export/clinician_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/pipeline.h"
#include "core/sim/motion.h"
#include "io/jobs/gait.h"
#include "io/jobs/simulate.h"
#include "io/rig_json.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_writer.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

constexpr double kSessionSeconds = 30.0;
// The bound: the cadence within 1 % of the simulator's stride frequency.
constexpr double kCadenceTolerance = 0.01;
// motion.cpp: the swing-phase knee flexion peaks at stride phase 0.72, where
// the thigh-shank distance is smallest (as tests/io/jobs/gait_job_test.cpp).
constexpr double kSwingPeakPhase = 0.72;

const test::SimSession& session_spec() {
  static const test::TempDir dir;
  static const test::SimSession spec = {.path = dir.file("walk.h5"),
                                        .seconds = kSessionSeconds,
                                        .seed = 3,
                                        .subject = "P07",
                                        .task = "treadmill walk",
                                        .operator_name = "A. Operator"};
  return spec;
}

// Recorded once per program.
const std::string& walk_session() {
  static const std::string path = [] {
    const RecordReport r = test::record_sim_session(session_spec());
    EXPECT_TRUE(r.closed_cleanly) << r.end_reason;
    return session_spec().path;
  }();
  return path;
}

// The simulator's stride frequency (Hz) of the motion record_sim_session
// drives: swing peaks of its stride phase over an hour (the session's own
// motion model, not the analysis).
double true_stride_hz() {
  SimulateOptions o;  // as record_sim_session sets it
  o.scenario = "gait";
  o.seed = session_spec().seed;
  o.imperfections = session_spec().imperfections;
  o.duration_s = std::max(3600.0, session_spec().seconds + 60.0);
  const sim::MotionModel motion(simulation_config(o).motion);
  std::vector<double> crossings;
  const double dt = 0.001;
  const auto rel = [&](double t) {
    const double d = motion.stride_phase(t, 0) - kSwingPeakPhase;
    return d - std::floor(d);
  };
  for (double t = 0.0; t + dt <= 3600.0; t += dt) {
    const double a = rel(t), b = rel(t + dt);
    if (b < a) crossings.push_back(t + (1.0 - a) / (1.0 - a + b) * dt);
  }
  return static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
}

const std::vector<std::string>& row_named(const ClinicianReport& r, const std::string& name) {
  for (const auto& row : r.gait_rows)
    if (!row.empty() && row[0] == name) return row;
  static const std::vector<std::string> none;
  ADD_FAILURE() << "no gait row " << name;
  return none;
}

// =========================================================== the report's data

TEST(ClinicianReport, GaitRowsAreTheGaitCsvStrings) {
  const ClinicianReport r = build_clinician_report({.session_path = walk_session()});
  GaitOptions g;
  g.session_path = walk_session();
  const GaitTable table = gait_parameter_table(run_gait(g));
  EXPECT_EQ(r.gait_header, table.header);
  ASSERT_EQ(r.gait_rows, table.rows);
  // The table is the parameters' one: left, right and SI of stride time,
  // cadence, step time ... (not an empty table that equals an empty one).
  EXPECT_GE(r.gait_rows.size(), 10u);
  EXPECT_EQ(r.gait_header.at(2), "left");
  EXPECT_EQ(r.gait_header.at(3), "right");
  // What the report prints: the same rows, each value the CSV's rounded to
  // the decimals shown (within half of the last one), distances in cm.
  ASSERT_EQ(r.gait_display_rows.size(), r.gait_rows.size());
  for (std::size_t i = 0; i < r.gait_rows.size(); ++i) {
    const auto& csv = r.gait_rows[i];
    const auto& shown = r.gait_display_rows[i];
    ASSERT_EQ(shown.size(), csv.size());
    EXPECT_EQ(shown[0], csv[0]);
    EXPECT_EQ(shown[1], csv[1] == "m" ? "cm" : csv[1]);
    const double scale = csv[1] == "m" ? 100.0 : 1.0;
    for (std::size_t c = 2; c < 5; ++c) {
      if (csv[c] == "n/a") {
        EXPECT_EQ(shown[c], "n/a");
        continue;
      }
      const std::size_t dot = shown[c].find('.');
      const int decimals =
          dot == std::string::npos ? 0 : static_cast<int>(shown[c].size() - dot - 1);
      EXPECT_NEAR(std::stod(shown[c]), (c == 4 ? 1.0 : scale) * std::stod(csv[c]),
                  0.5 * std::pow(10.0, -decimals) + 1e-12)
          << csv[0] << " column " << c;
    }
  }
}

// The simulated gait is symmetric by construction, yet its uncalibrated
// pairs give the knee pairs different ranges: every row in metres (the
// distances, the knee-pair ranges and their SI) is marked not comparable,
// the timing rows and counts are not, and the values stay the CSV's.
// The band beside the parameters (decision 0046): the default band's stride
// time 1.10 +- 0.07 s, each value marked by where it lies; rows without a band
// (distances, counts) carry none.
TEST(ClinicianReport, NamesItsBandAndMarksEachParameterAgainstIt) {
  const ClinicianReport r = build_clinician_report({.session_path = walk_session()});
  EXPECT_EQ(r.band_name, "default");
  ASSERT_EQ(r.gait_row_band.size(), r.gait_rows.size());
  ASSERT_EQ(r.gait_row_left_mark.size(), r.gait_rows.size());
  EXPECT_GE(r.band_citations.size(), 2u);  // Terrier & Deriaz, Schwartz et al.
  EXPECT_EQ(r.knee_flexion_band_mean_deg.size(), 101u);
  int banded = 0;
  for (std::size_t i = 0; i < r.gait_rows.size(); ++i) {
    const auto& row = r.gait_rows[i];
    if (row[0] == "stride time") {
      EXPECT_EQ(r.gait_row_band[i], "1.030 to 1.170");
      const double left = std::stod(row[2]);
      EXPECT_EQ(r.gait_row_left_mark[i], left < 1.03   ? gait::BandMark::kBelow
                                         : left > 1.17 ? gait::BandMark::kAbove
                                                       : gait::BandMark::kInside);
    }
    if (row[1] == "m" || row[1].empty()) {
      EXPECT_EQ(r.gait_row_band[i], "") << row[0];
      EXPECT_EQ(r.gait_row_left_mark[i], gait::BandMark::kNoValue);
    }
    banded += !r.gait_row_band[i].empty();
  }
  EXPECT_EQ(banded, 4);  // stride time, cadence, stride time CV, cadence of both legs
  const ClinicianReport t =
      build_clinician_report({.session_path = walk_session(), .band = "schwartz2008-free"});
  EXPECT_EQ(t.band_name, "schwartz2008-free");
  for (const auto& b : t.gait_row_band) EXPECT_EQ(b, "");  // a curve band only
  EXPECT_THROW(build_clinician_report({.session_path = walk_session(), .band = "none"}),
               metrack::Error);
}

TEST(ClinicianReport, AnUncalibratedSessionMarksItsDistanceRowsNotComparable) {
  const ClinicianReport r = build_clinician_report({.session_path = walk_session()});
  ASSERT_FALSE(r.calibrated);
  EXPECT_TRUE(r.uncalibrated_distances);
  ASSERT_EQ(r.gait_row_not_comparable.size(), r.gait_rows.size());
  int marked = 0;
  for (std::size_t i = 0; i < r.gait_rows.size(); ++i) {
    const std::string& name = r.gait_rows[i][0];
    const bool distance =
        name.starts_with("knee-pair distance") || name.ends_with("range of motion");
    const bool timing = name.find("time") != std::string::npos || name.starts_with("cadence") ||
                        name.starts_with("strides");
    if (distance) EXPECT_TRUE(r.gait_row_not_comparable[i]) << name;
    if (timing) EXPECT_FALSE(r.gait_row_not_comparable[i]) << name;
    marked += r.gait_row_not_comparable[i] ? 1 : 0;
  }
  EXPECT_GE(marked, 3);  // distance min, max, range of motion
  // The rule itself: only measured, uncalibrated distances.
  EXPECT_TRUE(metrack::io::gait_row_biased_by_calibration("m", true));
  EXPECT_FALSE(metrack::io::gait_row_biased_by_calibration("m", false));
  EXPECT_FALSE(metrack::io::gait_row_biased_by_calibration("s", true));
  EXPECT_FALSE(metrack::io::gait_row_biased_by_calibration("steps/min", true));
  EXPECT_FALSE(metrack::io::gait_row_biased_by_calibration("", true));
}

TEST(ClinicianReport, CadenceIsTheSimulatorsStrideFrequency) {
  const ClinicianReport r = build_clinician_report({.session_path = walk_session()});
  const double truth_steps_per_min = 120.0 * true_stride_hz();
  const auto& cadence = row_named(r, "cadence, both legs");
  ASSERT_EQ(cadence.size(), 5u);
  EXPECT_EQ(cadence[1], "steps/min");
  EXPECT_NEAR(std::stod(cadence[2]), truth_steps_per_min, kCadenceTolerance * truth_steps_per_min);
  const auto& stride = row_named(r, "stride time");
  for (int leg = 2; leg <= 3; ++leg)
    EXPECT_NEAR(std::stod(stride[static_cast<std::size_t>(leg)]), 1.0 / true_stride_hz(),
                kCadenceTolerance / true_stride_hz());
}

TEST(ClinicianReport, ValidSharesEqualACountOfTheSessionsReasons) {
  const ClinicianReport r = build_clinician_report({.session_path = walk_session()});
  const SessionReader reader(walk_session());
  const SessionWindow all = reader.read_frames(0, reader.frame_count());
  ASSERT_EQ(r.frames, reader.frame_count());  // the whole session
  EXPECT_EQ(r.from_s, all.time_s.front());
  EXPECT_EQ(r.to_s, all.time_s.back());
  ASSERT_EQ(r.quality.size(), reader.layout().pair_names.size());
  std::int64_t valid_all = 0;
  for (std::size_t p = 0; p < r.quality.size(); ++p) {
    SCOPED_TRACE(reader.layout().pair_names[p]);
    const auto valid = std::count(all.reason[p].begin(), all.reason[p].end(), 0);
    valid_all += valid;
    EXPECT_EQ(r.quality[p].pair, reader.layout().pair_names[p]);
    EXPECT_EQ(r.quality[p].valid_frames, valid);
    EXPECT_EQ(r.quality[p].frames, reader.frame_count());
    EXPECT_GE(r.quality[p].valid_percent, 0.0);
    EXPECT_LE(r.quality[p].valid_percent, 100.0);
    EXPECT_DOUBLE_EQ(r.quality[p].valid_percent, 100.0 * static_cast<double>(valid) /
                                                     static_cast<double>(reader.frame_count()));
    // The first frames fill the 40 ms window: never all valid, mostly valid.
    EXPECT_LT(r.quality[p].valid_percent, 100.0);
    EXPECT_GT(r.quality[p].valid_percent, 50.0);
  }
  EXPECT_DOUBLE_EQ(r.valid_percent_all, 100.0 * static_cast<double>(valid_all) /
                                            (static_cast<double>(reader.frame_count()) *
                                             static_cast<double>(r.quality.size())));
  // A simulated recording (--fast) drops nothing and its coils never stop.
  EXPECT_EQ(r.dropped_frames, 0);
  EXPECT_EQ(r.coil_alarms, 0);
  EXPECT_EQ(r.coil_silent_frames, 0);
  EXPECT_TRUE(r.closed_cleanly);
}

TEST(ClinicianReport, ARangeCountsOnlyItsFrames) {
  const ClinicianReport r =
      build_clinician_report({.session_path = walk_session(), .from_s = 5.0, .to_s = 20.0});
  const SessionReader reader(walk_session());
  const SessionWindow all = reader.read_frames(0, reader.frame_count());
  std::int64_t frames = 0, valid0 = 0;
  for (std::size_t f = 0; f < all.time_s.size(); ++f)
    if (all.time_s[f] >= 5.0 && all.time_s[f] <= 20.0) {
      ++frames;
      valid0 += all.reason[0][f] == 0 ? 1 : 0;
    }
  EXPECT_EQ(r.frames, frames);
  EXPECT_EQ(r.quality.at(0).valid_frames, valid0);
  EXPECT_GE(r.from_s, 5.0);
  EXPECT_LE(r.to_s, 20.0);
  // Open ends, as the CSV export takes them: NaN or an infinity.
  const ClinicianReport open = build_clinician_report(
      {.session_path = walk_session(), .from_s = -INFINITY, .to_s = std::nan("")});
  EXPECT_EQ(open.frames, reader.frame_count());
  // The 10 s trace from the middle of the range: 7.5 to 17.5 s.
  EXPECT_NEAR(r.trace_from_s, 7.5, 0.011);
  EXPECT_NEAR(r.trace_to_s, 17.5, 0.011);
  ASSERT_EQ(r.traces.size(), 2u);
  for (const ReportTrace& t : r.traces) {
    ASSERT_FALSE(t.time_s.empty());
    EXPECT_GE(t.time_s.front(), r.trace_from_s);
    EXPECT_LE(t.time_s.back(), r.trace_to_s);
    // 10 s of frames at 93.75 Hz.
    EXPECT_NEAR(static_cast<double>(t.time_s.size()), 10.0 * 93.75, 2.0);
  }
}

TEST(ClinicianReport, HeaderIsTheRecordingsMetadata) {
  const ClinicianReport r = build_clinician_report({.session_path = walk_session()});
  EXPECT_EQ(r.subject, "P07");
  EXPECT_EQ(r.task, "treadmill walk");
  EXPECT_EQ(r.operator_name, "A. Operator");
  EXPECT_EQ(r.session_name, "walk.h5");
  const SessionReader reader(walk_session());
  EXPECT_EQ(r.start_time_utc, reader.metadata().start_time_utc);
  EXPECT_FALSE(r.start_time_utc.empty());
  // The speed the simulator walked at (its default), read from the source label.
  ASSERT_NE(r.speed, "n/a") << r.source;
  EXPECT_EQ(r.speed.substr(r.speed.find(' ')), " m/s");
  EXPECT_DOUBLE_EQ(std::stod(r.speed), SimulateOptions{}.speed_m_per_s);
  EXPECT_EQ(r.speed_origin, "recording source");
  EXPECT_EQ(r.rig_fingerprint,
            rig_fingerprint(parse_rig(reader.layout().rig_json, "the session's rig")));
  EXPECT_EQ(r.rig_fingerprint.rfind("fnv1a64:", 0), 0u);
  // Recorded without a calibration.
  EXPECT_FALSE(r.calibrated);
  EXPECT_EQ(r.calibration_id, "none");
  EXPECT_FALSE(r.report_version.empty());
  // The simulated rig's placements: the left leg's thigh and shank.
  EXPECT_EQ(r.left_knee_pair, "A1-S0");
  EXPECT_EQ(r.right_knee_pair, "A0-S1");
  EXPECT_NE(r.left_knee_nodes.find("left"), std::string::npos) << r.left_knee_nodes;
}

TEST(ClinicianReport, CurvesAreEachLegsKneePairOverItsStrides) {
  const ClinicianReport r = build_clinician_report({.session_path = walk_session()});
  GaitOptions g;
  g.session_path = walk_session();
  const GaitJobResult gait_result = run_gait(g);
  ASSERT_EQ(r.curves.size(), 2u);
  for (const gait::Leg leg : gait::kLegs) {
    const ReportCurve& c = r.curves[static_cast<std::size_t>(gait::index(leg))];
    const gait::LegReport& lr = gait_result.report.leg(leg);
    EXPECT_EQ(c.leg, gait::to_string(leg));
    EXPECT_EQ(c.pair, lr.knee_pair);
    EXPECT_EQ(c.mean_m, lr.knee().curve_mean_m);
    EXPECT_EQ(c.sd_m, lr.knee().curve_sd_m);
    ASSERT_EQ(c.mean_m.size(), static_cast<std::size_t>(gait::kCurvePoints));
    // ~26 strides of ~1.05 s in 30 s, less the two cut ones.
    EXPECT_GT(c.strides, 20);
    // A knee pair swings by centimetres over a stride, its minimum (the
    // stride event) at 0 % or 100 %.
    const auto [lo, hi] = std::minmax_element(c.mean_m.begin(), c.mean_m.end());
    EXPECT_GT(*hi - *lo, 0.005);
    const auto at = lo - c.mean_m.begin();
    EXPECT_LT(std::min<std::ptrdiff_t>(at, 100 - at), 6) << at;
  }
  // Stride events: every one counted, not listed.
  int left = 0, right = 0;
  for (const auto& [t, label] : gait_stride_events(gait_result))
    (label == "stride left" ? left : right) += 1;
  EXPECT_EQ(r.stride_events_left, left);
  EXPECT_EQ(r.stride_events_right, right);
  EXPECT_TRUE(r.events.empty());  // the simulated session marks none
}

TEST(ClinicianReport, SpeedIsFoundInText) {
  EXPECT_EQ(speed_in_text("sim (gait 1 m/s, seed 1, rig seed 1)"), "1 m/s");
  EXPECT_EQ(speed_in_text("walk at 1.25 M/S"), "1.25 m/s");
  EXPECT_EQ(speed_in_text("treadmill 3.6 km/h incline 0"), "3.6 km/h");
  EXPECT_EQ(speed_in_text("treadmill walk"), "");
  EXPECT_EQ(speed_in_text(""), "");
}

// ================================================ dropped frames, coil alarms

// A copy of `from` with rows doctored: frames [100, 110) all "NaN or Inf
// input" (how the engine writes dropped frames), pair 3 "coil silent" at
// [400, 405) and [600, 602), and three events.
bool is_dropped(std::int64_t f) {
  return f >= 100 && f < 110;
}
bool is_silent(std::size_t pair, std::int64_t f) {
  return pair == 3 && ((f >= 400 && f < 405) || (f >= 600 && f < 602));
}

std::string doctored_copy(const std::string& from, const std::string& to) {
  const SessionReader reader(from);
  const SessionData d = reader.read_all();
  SessionLayout layout = d.layout;
  layout.raw = false;
  SessionWriter::Options options;
  options.fsync = false;
  SessionWriter w(to, layout, d.metadata, options);
  const std::size_t pairs = layout.pair_names.size();
  std::vector<double> dist(pairs), fm(pairs * 9), res(pairs), ref(pairs);
  std::vector<std::uint8_t> reason(pairs);
  std::vector<std::complex<double>> coil(static_cast<std::size_t>(layout.coils));
  for (std::int64_t f = 0; f < d.frame_count(); ++f) {
    const auto fi = static_cast<std::size_t>(f);
    for (std::size_t p = 0; p < pairs; ++p) {
      dist[p] = d.distance_m[p][fi];
      reason[p] = d.reason[p][fi];
      res[p] = d.phase_residual_rad[p][fi];
      ref[p] = d.reference_distance_m[p][fi];
      for (int k = 0; k < 9; ++k) fm[p * 9 + k] = d.field_matrix[p][fi * 9 + k];
      const bool dropped = is_dropped(f);
      const bool silent = is_silent(p, f);
      if (dropped || silent) {
        dist[p] = std::nan("");
        reason[p] = static_cast<std::uint8_t>(dropped ? InvalidReason::kNonFinite
                                                      : InvalidReason::kCoilSilent);
      }
    }
    for (std::size_t c = 0; c < coil.size(); ++c) coil[c] = d.coil_current_a[c][fi];
    FrameRecord rec;
    rec.end_sample = d.end_sample[fi];
    rec.time_s = d.time_s[fi];
    rec.distance_m = dist;
    rec.reason = reason;
    rec.field_matrix = fm;
    rec.phase_residual_rad = res;
    rec.coil_current_a = coil;
    rec.reference_distance_m = ref;
    w.append_frame(rec);
  }
  w.add_event(2.0, "speed change");
  w.add_event(3.0, "coil alarm: A1");
  w.add_event(1e6, "after the end");
  EXPECT_TRUE(w.close("duration reached"));
  return to;
}

TEST(ClinicianReport, DroppedFramesAndCoilAlarmsAreCountedWhereTheSessionHasThem) {
  const test::TempDir dir;
  const std::string path = doctored_copy(walk_session(), dir.file("doctored.h5"));
  const ClinicianReport r = build_clinician_report({.session_path = path});
  EXPECT_EQ(r.dropped_frames, 10);
  EXPECT_EQ(r.coil_silent_frames, 7);
  EXPECT_EQ(r.coil_alarms, 2);
  // Each pair lost the doctored frames the original had valid.
  const SessionReader reader(walk_session());
  const SessionWindow all = reader.read_frames(0, reader.frame_count());
  for (std::size_t p = 0; p < r.quality.size(); ++p) {
    std::int64_t valid = 0;
    for (std::int64_t f = 0; f < reader.frame_count(); ++f)
      valid +=
          all.reason[p][static_cast<std::size_t>(f)] == 0 && !is_dropped(f) && !is_silent(p, f);
    EXPECT_EQ(r.quality[p].valid_frames, valid) << r.quality[p].pair;
  }
  // Events within the range, in time order; the alarm among the alarms.
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].label, "speed change");
  EXPECT_EQ(r.events[1].label, "coil alarm: A1");
  ASSERT_EQ(r.alarm_events.size(), 1u);
  EXPECT_EQ(r.alarm_events[0].time_s, 3.0);
}

// ================================================================ bad input

TEST(ClinicianReport, BadSessionsAreRefusedByName) {
  const test::TempDir dir;
  const std::string truncated = dir.file("cut.h5");
  std::filesystem::copy_file(walk_session(), truncated);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(truncated) / 2);
  const std::string text = dir.file("notes.h5");
  std::ofstream(text) << "not a session\n";
  for (const std::string& bad : {truncated, text, dir.file("missing.h5")}) {
    SCOPED_TRACE(bad);
    try {
      build_clinician_report({.session_path = bad});
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
  // A knee pair the session lacks, by name.
  const std::string msg = test::error_message(
      [] { build_clinician_report({.session_path = walk_session(), .left_pair = "A9-S9"}); });
  EXPECT_NE(msg.find("A9-S9"), std::string::npos) << msg;
  // A range without frames.
  EXPECT_THROW(
      build_clinician_report({.session_path = walk_session(), .from_s = 500.0, .to_s = 600.0}),
      Error);
}

}  // namespace
}  // namespace metrack::io
