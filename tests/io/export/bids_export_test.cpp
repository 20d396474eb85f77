// The Motion-BIDS export (io/export/bids_export.h): two subjects x two
// sessions of simulated gait, checked by the real BIDS validator (pinned in
// packaging/bids-validator, installed by packaging/install-deps.sh) and read
// back against the sessions; a non-empty folder is refused without force, a
// damaged session by name with nothing written.
#include "io/export/bids_export.h"

#include <sys/wait.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/export/csv_export.h"
#include "io/jobs/gait.h"
#include "io/jobs/record.h"
#include "io/session_h5/session_reader.h"
#include "tests/io/export/export_test_sessions.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

namespace fs = std::filesystem;
using gait::Leg;

// Two subjects, two sessions each; the subject and task texts need sanitizing.
std::vector<std::string> four_sessions() {
  return {test::recorded_session({"p1a.h5", "P-01", "treadmill walk", 11, 6.0}),
          test::recorded_session({"p1b.h5", "P-01", "treadmill walk", 12, 6.0}),
          test::recorded_session({"p2a.h5", "P 02", "treadmill walk", 21, 6.0}),
          test::recorded_session({"p2b.h5", "P 02", "treadmill walk", 22, 6.0})};
}

std::vector<std::vector<std::string>> read_tsv(const std::string& path) {
  std::istringstream in(test::file_bytes(path));
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    rows.emplace_back(1);
    for (const char c : line) {
      if (c == '\t') {
        rows.back().emplace_back();
      } else {
        rows.back().back() += c;
      }
    }
  }
  return rows;
}

double number(const std::string& field) {
  if (field == "n/a") return NAN;
  double v = 0.0;
  const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
  EXPECT_TRUE(r.ec == std::errc() && r.ptr == field.data() + field.size()) << field;
  return v;
}

// "2026-12-16T09:30:00.123456Z" -> seconds since 1970 (NaN if malformed).
double utc_seconds(const std::string& iso) {
  std::tm tm{};
  double seconds = 0.0;
  if (std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%lfZ", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &seconds) != 6)
    return NAN;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm)) + seconds;
}

struct ValidatorRun {
  int exit_code = -1;
  std::string output;
};

// The validator's exit code and everything it printed.
ValidatorRun run_validator(const std::string& dataset) {
  const std::string node = METRACK_NODE, validator = METRACK_BIDS_VALIDATOR;
  ValidatorRun run;
  if (node.empty() || !fs::exists(validator)) {
    run.output = "the BIDS validator is not installed (node: \"" + node +
                 "\", validator: " + validator + "); run packaging/install-deps.sh";
    return run;
  }
  const std::string command = "'" + node + "' '" + validator + "' '" + dataset + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return run;
  char buf[4096];
  while (const std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) run.output.append(buf, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// A session to export, with the labels given ("" = derived).
BidsSessionInput input(const std::string& path, const std::string& subject = "",
                       const std::string& session = "") {
  BidsSessionInput in;
  in.session_path = path;
  in.subject_label = subject;
  in.session_label = session;
  return in;
}

BidsExportOptions four_session_options(const std::string& out_dir) {
  BidsExportOptions o;
  o.out_dir = out_dir;
  o.dataset_name = "metrack export test: treadmill gait";
  o.authors = {"metrack test suite"};
  for (const auto& path : four_sessions()) o.sessions.push_back(input(path));
  // Events the caller adds (as the gait code will: heel strikes, strides).
  o.sessions[0].extra_events = {{1.5, 0.0, "heel strike left"}, {0.5, 1.1, "stride left"}};
  o.sessions[3].extra_events = {{2.0, 0.0, "heel strike\tright"}};
  return o;
}

TEST(BidsExport, TwoSubjectsTwoSessionsPassTheValidator) {
  test::TempDir dir;
  const std::string out = dir.file("dataset");
  const BidsExportOptions o = four_session_options(out);
  const BidsExportResult result = export_bids(o);
  for (const auto& w : result.warnings) std::printf("export warning: %s\n", w.c_str());

  const ValidatorRun run = run_validator(out);
  std::printf("bids-validator exit code %d:\n%s\n", run.exit_code, run.output.c_str());
  ASSERT_EQ(run.exit_code, 0) << "the BIDS validator found errors (or did not run):\n"
                              << run.output;

  // Labels: sanitized metadata, sessions numbered in start time order.
  ASSERT_EQ(result.sessions.size(), 4u);
  EXPECT_EQ(result.sessions[0].subject, "P01");
  EXPECT_EQ(result.sessions[2].subject, "P02");
  EXPECT_EQ(result.sessions[0].task, "treadmillWalk");
  EXPECT_EQ(result.sessions[0].session, "1");
  EXPECT_EQ(result.sessions[1].session, "2");
  EXPECT_EQ(result.sessions[3].session, "2");

  const auto participants = read_tsv(out + "/participants.tsv");
  ASSERT_EQ(participants.size(), 3u);
  EXPECT_EQ(participants[1][0], "sub-P01");
  EXPECT_EQ(participants[2][0], "sub-P02");
  const auto description =
      nlohmann::json::parse(test::file_bytes(out + "/dataset_description.json"));
  EXPECT_EQ(description["BIDSVersion"], "1.9.0");
  EXPECT_EQ(description["DatasetType"], "raw");
  EXPECT_EQ(description["Name"], o.dataset_name);
  EXPECT_EQ(description["GeneratedBy"][0]["Name"], "metrack");

  // Every session's files against the session itself.
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& r = result.sessions[i];
    const SessionData s = SessionReader(r.session_path).read_all();
    const std::string folder = out + "/sub-" + r.subject + "/ses-" + r.session;
    const std::string stem =
        folder + "/motion/sub-" + r.subject + "_ses-" + r.session + "_task-" + r.task;
    for (const auto* tracksys : {"me", "optical"}) {
      const bool ref = std::string(tracksys) == "optical";
      const std::string base = stem + "_tracksys-" + tracksys;
      const auto motion = read_tsv(base + "_motion.tsv");
      const auto channels = read_tsv(base + "_channels.tsv");
      const auto sidecar = nlohmann::json::parse(test::file_bytes(base + "_motion.json"));
      ASSERT_EQ(static_cast<std::int64_t>(motion.size()), s.frame_count()) << base;
      ASSERT_EQ(channels.size(), 2 + s.layout.pair_names.size());  // header, latency, pairs
      EXPECT_EQ(channels[0],
                (std::vector<std::string>{"name", "component", "type", "tracked_point", "units",
                                          "sampling_frequency", "description"}));
      EXPECT_EQ(channels[1][2], "LATENCY");
      EXPECT_DOUBLE_EQ(sidecar["SamplingFrequency"].get<double>(), 93.75);
      EXPECT_EQ(sidecar["TaskName"], "treadmill walk");
      EXPECT_EQ(sidecar["MISCChannelCount"], s.layout.pairs());
      EXPECT_EQ(sidecar["MissingValues"], "n/a");
      for (std::size_t p = 0; p < s.layout.pair_names.size(); ++p) {
        EXPECT_EQ(channels[2 + p][0], s.layout.pair_names[p]);
        EXPECT_EQ(channels[2 + p][2], "MISC");
        EXPECT_EQ(channels[2 + p][4], "m");
      }
      for (std::int64_t f = 0; f < s.frame_count(); ++f) {
        const auto& row = motion[f];
        ASSERT_EQ(row.size(), 1 + s.layout.pair_names.size());
        EXPECT_EQ(number(row[0]), s.time_s[f] - s.time_s[0]);
        for (std::size_t p = 0; p < s.layout.pair_names.size(); ++p) {
          const double want =
              ref ? s.reference_distance_m[p][f] : (s.reason[p][f] == 0 ? s.distance_m[p][f] : NAN);
          if (std::isnan(want)) {
            EXPECT_EQ(row[1 + p], "n/a");
          } else {
            EXPECT_EQ(number(row[1 + p]), want) << base << " frame " << f;
          }
        }
      }
    }
    // scans.tsv: both motion files, taken at the start time plus the first frame.
    const auto scans = read_tsv(folder + "/sub-" + r.subject + "_ses-" + r.session + "_scans.tsv");
    ASSERT_EQ(scans.size(), 3u);
    EXPECT_EQ(scans[1][0], "motion/sub-" + r.subject + "_ses-" + r.session + "_task-" + r.task +
                               "_tracksys-me_motion.tsv");
    EXPECT_NEAR(utc_seconds(scans[1][1]) - utc_seconds(s.metadata.start_time_utc), s.time_s[0],
                1e-6)
        << scans[1][1] << " vs start " << s.metadata.start_time_utc;
    EXPECT_EQ(scans[2][1], scans[1][1]);  // the optical file: the same frames
  }
  // The caller's events, in onset order, on BIDS time (first frame = 0).
  {
    const auto& r = result.sessions[0];
    const SessionData s = SessionReader(r.session_path).read_all();
    const auto events = read_tsv(out +
                                 "/sub-P01/ses-1/motion/sub-P01_ses-1_task-treadmillWalk"
                                 "_events.tsv");
    ASSERT_EQ(events.size(), 3u + s.events.size());
    EXPECT_EQ(events[0], (std::vector<std::string>{"onset", "duration", "trial_type"}));
    EXPECT_EQ(number(events[1][0]), 0.5 - s.time_s[0]);
    EXPECT_EQ(events[1][2], "stride left");
    EXPECT_EQ(number(events[2][0]), 1.5 - s.time_s[0]);
  }
  EXPECT_EQ(read_tsv(out + "/sub-P02/ses-2/motion/sub-P02_ses-2_task-treadmillWalk_events.tsv")
                .at(1)
                .at(2),
            "heel strike right");
  // Nothing else was written: no temporary file anywhere.
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.is_regular_file()) {
      ++files;
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
    }
  EXPECT_EQ(files, result.files.size());
}

// The control: the validator's verdict is read, so a dataset it rejects fails.
TEST(BidsExport, ValidatorRejectsABrokenDataset) {
  test::TempDir dir;
  const std::string out = dir.file("dataset");
  BidsExportOptions o;
  o.out_dir = out;
  o.sessions = {input(four_sessions()[0])};
  export_bids(o);
  fs::remove(out + "/dataset_description.json");
  const ValidatorRun run = run_validator(out);
  EXPECT_EQ(run.exit_code, 1) << run.output;
}

TEST(BidsExport, NonEmptyFolderOnlyWithForce) {
  test::TempDir dir;
  const std::string out = dir.file("dataset");
  fs::create_directories(out);
  std::ofstream(out + "/my notes.txt") << "keep me\n";
  BidsExportOptions o;
  o.out_dir = out;
  o.sessions = {input(four_sessions()[0])};
  const std::string message = test::error_message([&] { export_bids(o); });
  EXPECT_NE(message.find("not empty"), std::string::npos) << message;
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 1);
  o.force = true;
  const BidsExportResult result = export_bids(o);
  EXPECT_TRUE(fs::exists(out + "/dataset_description.json"));
  EXPECT_EQ(test::file_bytes(out + "/my notes.txt"), "keep me\n");
  // Forced again over its own files: replaced, the user's file untouched.
  export_bids(o);
  EXPECT_EQ(test::file_bytes(out + "/my notes.txt"), "keep me\n");
}

TEST(BidsExport, DamagedSessionRefusedByNameNothingWritten) {
  test::TempDir dir;
  const auto good = four_sessions();
  const std::string cut = test::truncated_copy(good[1], dir.file("cut.h5"));
  BidsExportOptions o;
  o.out_dir = dir.file("new/dataset");
  o.sessions = {input(good[0]), input(cut)};
  std::string message = test::error_message([&] { export_bids(o); });
  std::printf("refused: %s\n", message.c_str());
  EXPECT_NE(message.find(cut), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir.file("new"))) << "a refused export created folders";

  // Labels the caller gives must be labels; two sessions must not collide.
  o.sessions = {input(good[0], "P-1")};
  message = test::error_message([&] { export_bids(o); });
  EXPECT_NE(message.find("letters and digits"), std::string::npos) << message;
  o.sessions = {input(good[0], "", "A"), input(good[1], "", "A")};
  message = test::error_message([&] { export_bids(o); });
  EXPECT_NE(message.find("would both be"), std::string::npos) << message;
  o.sessions = {input(good[0])};
  o.sessions[0].extra_events = {{NAN, 0.0, "broken"}};
  message = test::error_message([&] { export_bids(o); });
  EXPECT_NE(message.find("broken"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir.file("new")));
}

TEST(BidsExport, LabelsAreAlphanumeric) {
  EXPECT_EQ(bids_label("P 01/b"), "P01B");
  EXPECT_EQ(bids_label("P-01"), "P01");
  EXPECT_EQ(bids_label("Größe-3"), "Gre3");
  EXPECT_EQ(bids_label("--"), "");
  EXPECT_EQ(bids_label("..."), "");
}

// The label keeps what a number or a unit means: "1.0 m/s" must not become "10ms"
// (ten milliseconds).
TEST(BidsExport, LabelsKeepTheMeaningOfNumbersAndUnits) {
  EXPECT_EQ(bids_label("treadmill 1.0 m/s"), "treadmill1p0Mps");
  EXPECT_EQ(bids_label("treadmill 0.5 m/s"), "treadmill0p5Mps");
  EXPECT_NE(bids_label("treadmill 1.0 m/s"), bids_label("treadmill 10 ms"));
  EXPECT_EQ(bids_label("walk 2,5 km/h"), "walk2p5Kmph");
  EXPECT_EQ(bids_label("treadmill walk"), "treadmillWalk");
  EXPECT_EQ(bids_label("incline 5%"), "incline5pct");
  EXPECT_EQ(bids_label("dual-task + cognitive"), "dualTaskplusCognitive");
  EXPECT_EQ(bids_label("v1.2.3"), "v1p2p3");
  EXPECT_EQ(bids_label("end."), "end");  // a full stop is no decimal point
  for (const char* text : {"treadmill 1.0 m/s", "walk 2,5 km/h", "incline 5%", "Größe-3"})
    for (const char c : bids_label(text))
      EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(c))) << text;
}

// With a static trial the knee angles are six JNTANG channels (deg) after the
// pairs, the numbers of `metrack gait --static` for the whole session, and the
// dataset still passes the validator.
TEST(BidsExport, KneeAnglesAreJointAngleChannelsThatPassTheValidator) {
  test::TempDir dir;
  const auto record = [&](const std::string& scenario, const std::string& task, double s) {
    RecordOptions o;
    o.source.kind = SourceKind::kSimulated;
    o.source.fast = true;
    o.source.simulation.scenario = scenario;
    o.source.simulation.seed = 5;
    o.source.simulation.duration_s = s;
    o.source.simulation.rig_phases = true;  // the pose needs characterized sensors
    o.source.simulation.imperfections = "noise-only";
    o.duration_s = s;
    o.raw = false;
    o.metadata.subject = "P01";
    o.metadata.task = task;
    o.out_path = dir.file(task + ".h5");
    EXPECT_TRUE(run_record(o).closed_cleanly);
    return o.out_path;
  };
  const std::string still = record("stand", "static", 3.0);
  const std::string walk = record("gait", "walk", 12.0);
  std::vector<std::string> notes;
  BidsExportOptions o;
  o.out_dir = dir.file("dataset");
  o.authors = {"metrack test suite", "second author"};
  o.sessions.push_back(bids_session_input(walk, &notes, still));
  ASSERT_EQ(export_bids(o).sessions.size(), 1u);
  const ValidatorRun run = run_validator(o.out_dir);
  std::printf("bids-validator exit code %d:\n%s\n", run.exit_code, run.output.c_str());
  ASSERT_EQ(run.exit_code, 0) << run.output;

  GaitOptions g;
  g.session_path = walk;
  g.static_path = still;
  const GaitJobResult gait = run_gait(g);
  ASSERT_TRUE(gait.has_knee_angles());
  const std::string base = o.out_dir + "/sub-P01/ses-1/motion/sub-P01_ses-1_task-walk_tracksys-me";
  const auto channels = read_tsv(base + "_channels.tsv");
  const auto motion = read_tsv(base + "_motion.tsv");
  const auto sidecar = nlohmann::json::parse(test::file_bytes(base + "_motion.json"));
  const std::size_t pairs = 8;
  ASSERT_EQ(channels.size(), 2 + pairs + 6);
  EXPECT_EQ(sidecar["JNTANGChannelCount"], 6);
  EXPECT_EQ(sidecar["MISCChannelCount"], 8);
  EXPECT_EQ(sidecar["TrackedPointsCount"], 10);  // 8 pairs, 2 knees
  const char* names[] = {"knee_flexion_left",  "knee_adduction_left",  "knee_rotation_left",
                         "knee_flexion_right", "knee_adduction_right", "knee_rotation_right"};
  for (std::size_t c = 0; c < 6; ++c) {
    const auto& row = channels[2 + pairs + c];
    EXPECT_EQ(row[0], names[c]);
    EXPECT_EQ(row[1], "n/a");
    EXPECT_EQ(row[2], "JNTANG");
    EXPECT_EQ(row[3], c < 3 ? "left knee" : "right knee");
    EXPECT_EQ(row[4], "deg");
  }
  // Per frame: the gait result's angles (the shortest text that reads back
  // as the same double).
  ASSERT_EQ(motion.size(), gait.knee_angles.time_s.size());
  int compared = 0;
  for (std::size_t f = 0; f < motion.size(); ++f) {
    ASSERT_EQ(motion[f].size(), 1 + pairs + 6);
    for (const Leg leg : gait::kLegs) {
      const auto& k = gait.knee_angles.leg(leg);
      const std::size_t col = 1 + pairs + (leg == Leg::kLeft ? 0 : 3);
      const double want[] = {k.flexion_deg[f], k.adduction_deg[f], k.internal_rotation_deg[f]};
      for (std::size_t a = 0; a < 3; ++a) {
        const std::string& cell = motion[f][col + a];
        if (std::isnan(want[a])) {
          EXPECT_EQ(cell, "n/a");
          continue;
        }
        EXPECT_EQ(std::stod(cell), want[a]) << f;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 6000);
}

}  // namespace
}  // namespace metrack::io
