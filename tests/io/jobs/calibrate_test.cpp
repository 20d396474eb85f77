// The calibration job in process (io/jobs/calibrate.h): a calibration trained
// on a simulated rig with its default imperfections brings the distances
// closer to the simulator's truth, on the training and on a held-out
// recording; the reference's time alignment finds a known shift; a
// calibration set converted and read back holds the recordings as they were
// and retrains the same weights; the specs, the alignment option and the
// summaries against values worked out by hand.
#include "io/jobs/calibrate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/calibration/calibration_model.h"
#include "core/error.h"
#include "core/rig_identity.h"
#include "io/jobs/simulate.h"
#include "io/rig_json.h"
#include "io/session_h5/calibration_set.h"
#include "tests/support/reference_shift.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The MAE of `estimate` against `truth` over the frames where both are finite
// and the truth is within `range_m`, computed here from its definition.
double mae_m(const std::vector<double>& estimate, const std::vector<double>& truth,
             double range_m) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < estimate.size(); ++k)
    if (std::isfinite(estimate[k]) && std::isfinite(truth[k]) && truth[k] <= range_m) {
      sum += std::abs(estimate[k] - truth[k]);
      ++n;
    }
  return n ? sum / static_cast<double>(n) : kNaN;
}

// Two simulated gait recordings of one rig with the default imperfections
// (the biases a calibration is for): 20 s to train, 10 s to validate.
class CalibrateJob : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    SimulateOptions s;
    s.duration_s = 20.0;
    s.seed = 1;
    s.out_dir = dir_->file("train");
    train_ = new SimulateResult(run_simulate(s));
    s.duration_s = 10.0;
    s.seed = 2;
    s.out_dir = dir_->file("val");
    val_ = new SimulateResult(run_simulate(s));
  }
  static void TearDownTestSuite() {
    delete train_;
    delete val_;
    delete dir_;
  }
  static std::string spec(const SimulateResult& r) {
    return r.audio_path + ":" + r.reference_path;
  }
  static test::TempDir* dir_;
  static SimulateResult* train_;
  static SimulateResult* val_;
};
test::TempDir* CalibrateJob::dir_ = nullptr;
SimulateResult* CalibrateJob::train_ = nullptr;
SimulateResult* CalibrateJob::val_ = nullptr;

TEST_F(CalibrateJob, TrainingBringsTheDistancesCloserToTheSimulatorsTruth) {
  auto loaded = load_recordings({spec(*train_), spec(*val_)}, train_->rig_path, {}, 2, {}, false);
  ASSERT_EQ(loaded.size(), 2u);
  ASSERT_TRUE(loaded[0].fields) << loaded[0].error;
  ASSERT_TRUE(loaded[1].fields) << loaded[1].error;
  const RecordingFields& tr = *loaded[0].fields;
  const RecordingFields& va = *loaded[1].fields;
  TrainOptions o;
  o.method = "paper-gd";
  const CalibrateReport report = calibrate_recordings({&tr}, {&va}, o, "fp");
  EXPECT_FALSE(report.cancelled);
  EXPECT_EQ(report.calibration.rig_fingerprint, "fp");
  ASSERT_EQ(report.calibration.pairs.size(), tr.pairs.size());  // every pair trained

  // Per pair and recording, the error against the reference (the simulator's
  // truth, written to reference.tsv) by its definition here.
  double before_sum[2] = {0, 0}, after_sum[2] = {0, 0};
  int pairs[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    const RecordingFields& rec = k == 0 ? tr : va;
    const auto& evals = k == 0 ? report.training : report.validation;
    for (const PairSeries& p : rec.pairs) {
      const double before = mae_m(pair_distances(p, nullptr), p.truth_m, o.max_distance_m);
      const double after =
          mae_m(pair_distances(p, &report.calibration), p.truth_m, o.max_distance_m);
      if (!std::isfinite(before)) continue;  // never within range
      before_sum[k] += before;
      after_sum[k] += after;
      ++pairs[k];
      // evaluate_recordings reports the same figures.
      bool found = false;
      for (const PairEvaluation& e : evals)
        if (e.pair == p.name && e.recording == rec.label) {
          found = true;
          EXPECT_NEAR(e.before.mae_m, before, 1e-12) << p.name;
          EXPECT_NEAR(e.after.mae_m, after, 1e-12) << p.name;
        }
      EXPECT_TRUE(found) << p.name;
    }
    ASSERT_GT(pairs[k], 0);
    const double mean_before = before_sum[k] / pairs[k], mean_after = after_sum[k] / pairs[k];
    EXPECT_LT(mean_after, 0.5 * mean_before)
        << (k == 0 ? "training" : "validation") << ": mean MAE " << mean_before << " m -> "
        << mean_after << " m";
    const MaeSummary sb = summarize(evals, false), sa = summarize(evals, true);
    EXPECT_NEAR(sb.mean_m, mean_before, 1e-12);
    EXPECT_NEAR(sa.mean_m, mean_after, 1e-12);
  }
  // The report names what it trained and both tables.
  const std::string text = format_calibrate_report(report);
  EXPECT_NE(text.find("training recordings:"), std::string::npos) << text;
  EXPECT_NE(text.find("validation recordings:"), std::string::npos) << text;
}

// A reference with every time stamp 135 ms early (its clock behind the
// audio's; 27 samples at 200 Hz, so the shifted samples fall on the same
// motion): auto alignment finds the offset within one frame, and that offset
// given by hand gives the unshifted recording's reference distances.
TEST_F(CalibrateJob, AutoAlignmentFindsAKnownShiftOfTheReference) {
  const double shift_s = 0.135;
  const std::string shifted = dir_->file("shifted.tsv");
  test::shift_reference(val_->reference_path, shifted, -shift_s);
  const RecordingFields plain =
      read_recording(val_->rig_path, val_->audio_path, val_->reference_path, {}, {}, false);
  RecordingFields rec = read_recording(val_->rig_path, val_->audio_path, shifted, {},
                                       parse_alignment("auto"), false);
  ASSERT_TRUE(rec.alignment);
  EXPECT_EQ(alignment_name(rec), "auto");
  const double frame_s = plain.pairs[0].time_s[1] - plain.pairs[0].time_s[0];
  EXPECT_NEAR(rec.reference_offset_s, shift_s, frame_s);
  // The exact shift by hand: the reference distances of the unshifted file.
  // The time stamps are written to the microsecond; the rig's points move
  // under 5 m/s, so they differ by under 5 um.
  set_reference_offset(rec, shift_s);
  ASSERT_EQ(rec.pairs.size(), plain.pairs.size());
  for (std::size_t p = 0; p < rec.pairs.size(); ++p) {
    ASSERT_EQ(rec.pairs[p].truth_m.size(), plain.pairs[p].truth_m.size());
    for (std::size_t n = 0; n < rec.pairs[p].truth_m.size(); ++n) {
      const double a = rec.pairs[p].truth_m[n], b = plain.pairs[p].truth_m[n];
      if (std::isfinite(a) && std::isfinite(b)) {
        EXPECT_NEAR(a, b, 5e-6) << p << " " << n;
      }
    }
  }
  EXPECT_EQ(alignment_name(plain), "none");
}

TEST_F(CalibrateJob, ACalibrationSetConvertedAndReadBackIsEqualAndRetrainsTheSameWeights) {
  const RecordingFields tr =
      load_recording(spec(*train_), train_->rig_path, parse_alignment("0.01"), {}, false);
  const RecordingFields va = load_recording(spec(*val_), train_->rig_path, {}, {}, false);
  TrainOptions o;
  o.method = "lm";
  const CalibrateReport report = calibrate_recordings({&tr}, {&va}, o, tr.rig_fingerprint);
  // The calibration names the hardware it was trained on, field by field.
  {
    const auto expected = rig_hardware_fields(parse_rig(tr.rig_json, "the recording's rig"));
    ASSERT_EQ(report.calibration.rig_hardware.size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      EXPECT_EQ(report.calibration.rig_hardware[k].name, expected[k].name);
      EXPECT_EQ(report.calibration.rig_hardware[k].value, expected[k].value);
    }
  }
  const CalibrationSet made =
      make_calibration_set(report, {&tr}, {&va}, o, tr.rig_json, "Operator");
  const std::string path = dir_->file("set.h5");
  write_calibration_set_file(path, made, {train_->audio_path, val_->audio_path}, false);
  // Never over an existing file unless forced.
  EXPECT_THROW(write_calibration_set_file(path, made, {}, false), Error);

  const CalibrationSet set = read_calibration_set(path);
  EXPECT_EQ(set.calibration_json, calibration_text(report.calibration));
  EXPECT_EQ(set.rig_json, tr.rig_json);
  EXPECT_EQ(set.rig_fingerprint, tr.rig_fingerprint);
  EXPECT_EQ(set.operator_name, "Operator");
  EXPECT_EQ(set.results.size(), report.training.size() + report.validation.size());
  std::vector<bool> is_validation;
  const std::vector<RecordingFields> back = recordings_of_set(set, &is_validation);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(is_validation, (std::vector<bool>{false, true}));
  for (int k = 0; k < 2; ++k) {
    const RecordingFields& a = k == 0 ? tr : va;
    const RecordingFields& b = back[k];
    EXPECT_EQ(b.label, a.label);
    EXPECT_EQ(b.reference_offset_s, a.reference_offset_s);
    EXPECT_EQ(b.duration_s, a.duration_s);
    EXPECT_EQ(b.estimator, a.estimator);
    EXPECT_EQ(set.recordings[k].alignment, alignment_name(a));
    ASSERT_EQ(b.pairs.size(), a.pairs.size());
    for (std::size_t p = 0; p < a.pairs.size(); ++p) {
      const PairSeries &x = a.pairs[p], &y = b.pairs[p];
      EXPECT_EQ(y.name, x.name);
      EXPECT_EQ(y.scale, x.scale);
      EXPECT_EQ(y.prior, x.prior);
      EXPECT_EQ(y.time_s, x.time_s);
      EXPECT_EQ(y.valid, x.valid);
      ASSERT_EQ(y.ratio.size(), x.ratio.size());
      for (std::size_t n = 0; n < x.ratio.size(); ++n) EXPECT_EQ(y.ratio[n], x.ratio[n]);
      ASSERT_EQ(y.truth_m.size(), x.truth_m.size());
      for (std::size_t n = 0; n < x.truth_m.size(); ++n)
        EXPECT_TRUE(y.truth_m[n] == x.truth_m[n] ||
                    (std::isnan(y.truth_m[n]) && std::isnan(x.truth_m[n])))
            << p << " " << n;
    }
  }
  // Retrained with the set's phases, the same weights.
  TrainOptions again = o;
  again.phases = set.phases_rad;
  const CalibrationFile retrained = train_calibration({&back[0]}, again, nullptr);
  ASSERT_EQ(retrained.pairs.size(), report.calibration.pairs.size());
  for (const auto& [name, p] : report.calibration.pairs)
    for (int k = 0; k < calibration::kWeightCount; ++k)
      EXPECT_NEAR(retrained.pairs.at(name).calibration.weights[k], p.calibration.weights[k],
                  1e-12 * std::max(1.0, std::abs(p.calibration.weights[k])))
          << name << " " << k;
}

TEST(CalibrateSpecs, NameTheirFilesAndRefuseEmptyParts) {
  EXPECT_TRUE(is_session_spec("s.h5"));
  EXPECT_FALSE(is_session_spec("s.h5:r.tsv"));
  EXPECT_FALSE(is_session_spec("a.wav"));
  EXPECT_EQ(spec_files("s.h5", "rig.json"), (std::vector<std::string>{"s.h5"}));
  EXPECT_EQ(spec_files("a.wav:r.tsv", "rig.json"),
            (std::vector<std::string>{"rig.json", "a.wav", "r.tsv"}));
  EXPECT_EQ(spec_files("my.json:a.wav:r.tsv", "rig.json"),
            (std::vector<std::string>{"my.json", "a.wav", "r.tsv"}));
  const std::string empty = test::error_message([] { spec_files("a.wav:", "rig.json"); });
  EXPECT_NE(empty.find("REFERENCE part is empty"), std::string::npos) << empty;
  const std::string many = test::error_message([] { spec_files("a:b:c:d", "rig.json"); });
  EXPECT_NE(many.find("a:b:c:d"), std::string::npos) << many;
  const std::string no_rig = test::error_message([] { load_recording("a.wav:r.tsv", "", {}); });
  EXPECT_NE(no_rig.find("--rig"), std::string::npos) << no_rig;
}

TEST(CalibrateAlignment, ParsesItsThreeForms) {
  EXPECT_EQ(parse_alignment("none").mode, ReferenceAlignment::Mode::kNone);
  EXPECT_EQ(parse_alignment("").mode, ReferenceAlignment::Mode::kNone);
  EXPECT_EQ(parse_alignment("auto").mode, ReferenceAlignment::Mode::kAuto);
  const ReferenceAlignment fixed = parse_alignment("-0.64");
  EXPECT_EQ(fixed.mode, ReferenceAlignment::Mode::kFixed);
  EXPECT_EQ(fixed.offset_s, -0.64);
  for (const char* bad : {"soon", "0.1s", "nan", "7200"}) {
    const std::string msg = test::error_message([&] { parse_alignment(bad); });
    EXPECT_NE(msg.find(std::string("--align ") + bad), std::string::npos) << msg;
  }
}

// Hand-made series: the pair whose reference varies most, and the mean and
// worst of per-pair MAEs.
TEST(CalibrateSummaries, MostMovingPairAndMaeSummaryByHand) {
  RecordingFields rec;
  rec.pairs.resize(3);
  rec.pairs[0].name = "still";
  rec.pairs[0].truth_m = {0.3, 0.3, 0.3, 0.3};
  rec.pairs[1].name = "moving";
  rec.pairs[1].truth_m = {0.1, 0.5, 0.1, 0.5};  // sd 0.2
  rec.pairs[2].name = "some";
  rec.pairs[2].truth_m = {0.2, 0.3, kNaN, 0.2};  // sd 0.047
  EXPECT_EQ(most_moving_pair(rec), "moving");
  EXPECT_EQ(most_moving_pair(RecordingFields{}), "");

  std::vector<PairEvaluation> evals(3);
  const double before[3] = {0.02, 0.04, 0.09}, after[3] = {0.01, 0.03, 0.005};
  for (int k = 0; k < 3; ++k) {
    evals[k].recording = "r";
    evals[k].pair = "p" + std::to_string(k);
    evals[k].before.count = evals[k].after.count = 10;
    evals[k].before.mae_m = before[k];
    evals[k].after.mae_m = after[k];
  }
  evals.push_back(evals[0]);
  evals.back().pair = "none";
  evals.back().before.count = evals.back().after.count = 0;  // never within range: left out
  const MaeSummary b = summarize(evals, false), a = summarize(evals, true);
  EXPECT_EQ(b.pairs, 3u);
  EXPECT_NEAR(b.mean_m, 0.05, 1e-15);
  EXPECT_EQ(b.max_m, 0.09);
  EXPECT_EQ(b.worst, "p2 (r)");
  EXPECT_NEAR(a.mean_m, 0.015, 1e-15);
  EXPECT_EQ(a.max_m, 0.03);
  EXPECT_EQ(a.worst, "p1 (r)");
}

}  // namespace
}  // namespace metrack::io
