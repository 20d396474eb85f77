// The calibration wizard, offscreen (issue 11). QTest runs the wizard on the
// simulated rig as a lab would: two gait training recordings and one
// validation recording made in the wizard, aligned (nothing to align: the
// simulator's truth is stored on the audio clock), trained, judged against
// the noise floor of the same recording, saved, checked with h5py, retrained
// from its calibration set, and compared with `metrack calibrate` on the same
// sessions. Then bad input: each shows a message on its page and keeps Next
// disabled.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <QAbstractButton>
#include <QApplication>
#include <QComboBox>
#include <QLabel>
#include <QMenuBar>
#include <QTableWidget>
#include <QToolBar>
#include <QWizard>

#include "io/calibration_json.h"
#include "io/jobs/calibrate.h"
#include "io/jobs/record.h"
#include "io/jobs/simulate.h"
#include "io/session_h5/calibration_set.h"
#include "tests/support/qt_wait.h"
#include "tests/support/reference_shift.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"
#include "ui/calibrate/calibrate_workspace.h"
#include "ui/live/live_workspace.h"
#include "ui/plots/plot_widget.h"
#include "ui/shell/shell_window.h"
#include "ui/live/source_panel.h"

namespace {

using metrack::test::shift_reference;

using metrack::test::wait_until;
using metrack::ui::CalibrateWorkspace;
using Entry = CalibrateWorkspace::Entry;

bool next_enabled(const CalibrateWorkspace& ws) {
  return ws.wizard()->button(QWizard::NextButton)->isEnabled();
}

bool loaded_all(const CalibrateWorkspace& ws) {
  if (ws.busy()) return false;
  for (const auto& e : ws.entries())
    if (e.state == Entry::State::kQueued || e.state == Entry::State::kLoading ||
        e.state == Entry::State::kRecording)
      return false;
  return true;
}

std::map<std::string, std::array<double, 27>> weights_of(const metrack::io::CalibrationFile& f) {
  std::map<std::string, std::array<double, 27>> out;
  for (const auto& [name, p] : f.pairs)
    std::copy(p.calibration.weights.begin(), p.calibration.weights.end(), out[name].begin());
  return out;
}

void expect_same_weights(const metrack::io::CalibrationFile& a,
                         const metrack::io::CalibrationFile& b, const char* what) {
  const auto wa = weights_of(a), wb = weights_of(b);
  ASSERT_EQ(wa.size(), wb.size()) << what;
  for (const auto& [name, w] : wa)
    for (int k = 0; k < 27; ++k)
      EXPECT_NEAR(wb.at(name)[k], w[k], 1e-12 * std::max(1.0, std::abs(w[k])))
          << what << " " << name << " w" << k;
}

// The Train page's state column says why each pair stopped in words, never
// the report's key ("max_iterations"); `contains`, if given, is in one.
void expect_stop_reasons_in_words(const CalibrateWorkspace& ws, const QString& contains) {
  auto* table = ws.findChild<QTableWidget*>("calibrationTrainTable");
  ASSERT_NE(table, nullptr);
  ASSERT_GT(table->rowCount(), 0);
  QStringList states;
  for (int r = 0; r < table->rowCount(); ++r) {
    const QString state = table->item(r, 3) ? table->item(r, 3)->text() : QString();
    EXPECT_FALSE(state.isEmpty()) << r;
    EXPECT_FALSE(state.contains('_')) << state.toStdString();
    states << state;
  }
  if (!contains.isEmpty())
    EXPECT_TRUE(states.join('\n').contains(contains)) << states.join(" | ").toStdString();
}

TEST(CalibrateWorkspace, TheWholeWizardOnTheSimulatedRig) {
  const metrack::test::TempDir dir;
  CalibrateWorkspace ws;
  ws.resize(1200, 800);
  ws.show();
  ws.setRecordFolder(QString::fromStdString(dir.file("cal")));
  ASSERT_TRUE(ws.useSimulatedRig("default", 1, true)) << ws.lastMessage().toStdString();
  QWizard* wizard = ws.wizard();
  ASSERT_EQ(wizard->currentId(), CalibrateWorkspace::kRigPage);
  wizard->next();
  ASSERT_EQ(wizard->currentId(), CalibrateWorkspace::kCollectPage)
      << ws.lastMessage().toStdString();
  EXPECT_FALSE(next_enabled(ws));  // nothing recorded yet

  // Page 2: record two training and one validation gait recordings.
  constexpr double kSeconds = 30.0;
  for (const bool validation : {false, false, true}) {
    ASSERT_TRUE(ws.recordNow("gait", validation, kSeconds)) << ws.lastMessage().toStdString();
    EXPECT_TRUE(ws.recordingData());
    ASSERT_TRUE(wait_until([&] { return loaded_all(ws); }, 120000));
  }
  ASSERT_EQ(ws.entries().size(), 3u);
  for (const auto& e : ws.entries())
    ASSERT_EQ(e.state, Entry::State::kLoaded)
        << e.title.toStdString() << ": " << e.message.toStdString();
  // Every pair is covered: gait spans several cm per pair, but narrow ranges warn.
  for (const auto& c : ws.coverage()) EXPECT_GE(c.in_range(), 27u);
  ASSERT_TRUE(next_enabled(ws));
  wizard->next();

  // Page 3: the simulator's truth is stored on the audio clock.
  ASSERT_EQ(wizard->currentId(), CalibrateWorkspace::kAlignPage);
  ASSERT_TRUE(wait_until([&] { return next_enabled(ws); }, 10000));
  for (const auto& e : ws.entries()) EXPECT_EQ(e.fields->reference_offset_s, 0.0);
  wizard->next();

  // Page 4: train (LM), Next only once done.
  ASSERT_EQ(wizard->currentId(), CalibrateWorkspace::kTrainPage);
  EXPECT_FALSE(next_enabled(ws));
  ASSERT_TRUE(ws.startTraining("lm", 2));
  ASSERT_TRUE(wait_until([&] { return ws.report() && !ws.busy(); }, 120000))
      << ws.lastMessage().toStdString();
  ASSERT_TRUE(next_enabled(ws));
  expect_stop_reasons_in_words(ws, {});
  wizard->next();

  // Page 5: the validation figure, against the uncalibrated one and the
  // noise floor of the same recording (the same motion on ideal hardware).
  ASSERT_EQ(wizard->currentId(), CalibrateWorkspace::kResultsPage);
  const auto& report = *ws.report();
  ASSERT_FALSE(report.validation.empty());
  const double before = metrack::io::summarize(report.validation, false).mean_m;
  const double after = metrack::io::summarize(report.validation, true).mean_m;
  // The validation recording's motion (the third made: seed 3) on ideal hardware.
  const std::string floor_path = dir.file("noise-only.h5");
  ASSERT_TRUE(metrack::test::record_sim_session({.path = floor_path,
                                                 .seconds = kSeconds,
                                                 .raw = true,  // calibrate re-processes them
                                                 .seed = 3,
                                                 .imperfections = "noise-only"})
                  .closed_cleanly);
  const auto noise = metrack::io::read_session_recording(floor_path);
  const double noise_floor =
      metrack::io::summarize(metrack::io::evaluate_recordings({&noise}, nullptr, 0.6), false)
          .mean_m;
  std::printf("validation mean MAE: %.3f cm uncalibrated, %.3f cm calibrated; noise-only %.3f cm\n",
              100 * before, 100 * after, 100 * noise_floor);
  EXPECT_LT(after, before);
  EXPECT_LE(after, 1.25 * noise_floor);
  // The table shows the same mean as the report (the CLI's figure).
  QTableWidget* table = ws.resultsTable();
  ASSERT_GE(table->rowCount(), 10);
  EXPECT_EQ(table->item(8, 0)->text(), "mean MAE");
  EXPECT_EQ(table->item(8, 5)->text(), QString::number(100 * after, 'f', 3));
  wizard->next();

  // Page 6: save both files, then apply.
  ASSERT_EQ(wizard->currentId(), CalibrateWorkspace::kSavePage);
  const std::string json = dir.file("cal/calibration.json"), set = dir.file("cal/set.h5");
  ASSERT_TRUE(ws.save(QString::fromStdString(json), QString::fromStdString(set), "JD"))
      << ws.lastMessage().toStdString();
  // Saving again does not replace them unless asked.
  EXPECT_FALSE(ws.save(QString::fromStdString(json), QString::fromStdString(set), "JD"));
  EXPECT_NE(ws.lastMessage().indexOf("calibration.json"), -1) << ws.lastMessage().toStdString();
  QString applied;
  QObject::connect(&ws, &CalibrateWorkspace::calibrationApplied,
                   [&](const QString& p) { applied = p; });
  ASSERT_TRUE(ws.applyCalibration());
  EXPECT_EQ(applied.toStdString(), json);

  // The calibration set: h5py reads the documented layout with every
  // recording's SHA-256.
  std::string sessions;
  std::vector<std::string> session_paths;
  for (const auto& e : ws.entries()) {
    session_paths.push_back(e.spec.toStdString());
    sessions += " " + e.spec.toStdString();
  }
  const std::string out = dir.file("h5py.txt");
  const std::string cmd = std::string(METRACK_H5PY_PYTHON) + " " + METRACK_SOURCE_DIR +
                          "/tests/support/check_calibration_set.py " + set + " " + json + sessions +
                          " > " + out + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << std::ifstream(out).rdbuf();
  EXPECT_EQ(metrack::io::read_calibration_set(set).operator_name, "JD");

  // Retraining from the set gives the same weights; so does the CLI's
  // calibrate on the same sessions.
  const auto saved = metrack::io::read_calibration_file(json);
  metrack::io::CalibrateOptions from_set;
  from_set.set_path = set;
  from_set.train_options.method = "lm";
  expect_same_weights(saved, metrack::io::run_calibrate(from_set).calibration, "from the set");
  metrack::io::CalibrateOptions cli;
  cli.train = {session_paths[0], session_paths[1]};
  cli.validate = {session_paths[2]};
  cli.train_options.method = "lm";
  expect_same_weights(saved, metrack::io::run_calibrate(cli).calibration, "the CLI");

  // The precise estimator (issue 13): trained on smoothed copies, the same
  // weights as the CLI's calibrate --estimator precise; saved with its
  // estimator, and applied live (with the causal precise). The loaded recordings
  // stay the paper's.
  ASSERT_TRUE(ws.startTraining("lm", 2, 0.6, "precise"));
  ASSERT_TRUE(wait_until([&] { return ws.report() && !ws.busy(); }, 120000))
      << ws.lastMessage().toStdString();
  EXPECT_EQ(ws.report()->calibration.estimator, "precise");
  cli.estimator = "precise";
  expect_same_weights(ws.report()->calibration, metrack::io::run_calibrate(cli).calibration,
                      "the CLI, precise");
  for (const auto& e : ws.entries()) EXPECT_EQ(e.fields->estimator, "paper");
  const std::string precise_json = dir.file("cal/precise.json");
  ASSERT_TRUE(ws.save(QString::fromStdString(precise_json), "", "JD"))
      << ws.lastMessage().toStdString();
  EXPECT_EQ(metrack::io::read_calibration_file(precise_json).estimator, "precise");
  applied.clear();
  EXPECT_TRUE(ws.applyCalibration());
  EXPECT_EQ(applied.toStdString(), precise_json);
  EXPECT_NE(ws.lastMessage().indexOf("precise estimator"), -1) << ws.lastMessage().toStdString();
}

std::string simulate(const metrack::test::TempDir& dir, const std::string& name,
                     const std::string& scenario, double seconds, std::uint64_t rig_seed = 1) {
  metrack::io::SimulateOptions sim;
  sim.scenario = scenario;
  sim.duration_s = seconds;
  sim.rig_seed = rig_seed;
  sim.out_dir = dir.file(name);
  metrack::io::run_simulate(sim);
  return dir.file(name);
}

// One default training method, the command line's (metrack calibrate).
TEST(CalibrateWorkspace, TheWizardTrainsWithTheCommandLinesDefaultMethod) {
  CalibrateWorkspace ws;
  auto* method = ws.findChild<QComboBox*>("calibrationMethod");
  ASSERT_NE(method, nullptr);
  EXPECT_EQ(method->currentData().toString().toStdString(), metrack::io::TrainOptions{}.method);
}

// The coverage histogram counts samples: before any recording its y axis
// runs from 0 up, not around zero (-5 ... 5).
TEST(CalibrateWorkspace, TheEmptyCoverageHistogramStartsAtZero) {
  CalibrateWorkspace ws;
  ws.resize(1200, 800);
  ws.show();
  ASSERT_TRUE(ws.useSimulatedRig("default", 1, true)) << ws.lastMessage().toStdString();
  ws.wizard()->next();
  ASSERT_EQ(ws.wizard()->currentId(), CalibrateWorkspace::kCollectPage);
  ws.tick();
  QApplication::processEvents();
  auto* histogram = ws.findChild<metrack::ui::PlotWidget*>("calibrationCoverageHistogram");
  ASSERT_NE(histogram, nullptr);
  const auto [lo, hi] = histogram->yRange();
  EXPECT_EQ(lo, 0.0);
  EXPECT_GT(hi, lo);
}

TEST(CalibrateWorkspace, ReferencesAreAlignedAndBadInputKeepsNextDisabled) {
  const metrack::test::TempDir dir;
  CalibrateWorkspace ws;
  ws.resize(1200, 800);
  ws.show();
  ws.setRecordFolder(QString::fromStdString(dir.file("cal")));
  ASSERT_TRUE(ws.useSimulatedRig("default", 1, true));
  QWizard* wizard = ws.wizard();
  wizard->next();
  ASSERT_EQ(wizard->currentId(), CalibrateWorkspace::kCollectPage);

  // Audio + a reference 137 ms late on its own clock (its stamps early).
  const std::string g = simulate(dir, "gait", "gait", 20.0);
  shift_reference(g + "/reference.tsv", dir.file("late.tsv"), -0.137);
  ws.addRecording(QString::fromStdString(g + "/rig.json:" + g + "/raw.wav:" + dir.file("late.tsv")),
                  false);
  ASSERT_TRUE(wait_until([&] { return loaded_all(ws); }, 60000));
  ASSERT_EQ(ws.entries()[0].state, Entry::State::kLoaded) << ws.entries()[0].message.toStdString();

  // A pair with too few samples: a quarter-second recording (fewer frames
  // than the 27 weights) as the only other training data does not help;
  // with it alone the page refuses. First alone:
  {
    CalibrateWorkspace short_ws;
    short_ws.setRecordFolder(QString::fromStdString(dir.file("short")));
    ASSERT_TRUE(short_ws.useSimulatedRig("default", 1, true));
    short_ws.wizard()->next();
    ASSERT_TRUE(short_ws.recordNow("gait", false, 0.25));
    ASSERT_TRUE(wait_until([&] { return loaded_all(short_ws); }, 60000));
    ASSERT_EQ(short_ws.entries()[0].state, Entry::State::kLoaded)
        << short_ws.entries()[0].message.toStdString();
    EXPECT_FALSE(next_enabled(short_ws));
    for (const auto& c : short_ws.coverage())
      EXPECT_EQ(c.verdict(), metrack::calibration::PairCoverage::Verdict::kTooFew);
  }

  // A reference that lacks a pair's nodes, another rig's recording, a
  // corrupt session: each refused by name, Next disabled until removed.
  {
    // The reference without node S3's columns (S3_x, S3_y, S3_z, S3_q*).
    std::ifstream in(g + "/reference.tsv");
    std::ofstream o(dir.file("no-s3.tsv"));
    std::string line;
    std::vector<bool> keep;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') {
        o << line << "\n";
        continue;
      }
      std::stringstream cols(line);
      std::string col, kept;
      std::vector<std::string> all;
      while (std::getline(cols, col, '\t')) all.push_back(col);
      if (keep.empty())
        for (const auto& c : all) keep.push_back(c.rfind("S3_", 0) != 0);
      for (std::size_t k = 0; k < all.size() && k < keep.size(); ++k)
        if (keep[k]) kept += (kept.empty() ? "" : "\t") + all[k];
      o << kept << "\n";
    }
  }
  const std::string other = simulate(dir, "other", "gait", 3.0, 7);
  {
    std::ofstream o(dir.file("corrupt.h5"), std::ios::binary);
    o << "\x89HDF\r\n\x1a\n" << std::string(4000, 'x');
  }
  ws.addRecording(
      QString::fromStdString(g + "/rig.json:" + g + "/raw.wav:" + dir.file("no-s3.tsv")), false);
  ws.addRecording(
      QString::fromStdString(other + "/rig.json:" + other + "/raw.wav:" + other + "/reference.tsv"),
      true);
  ws.addRecording(QString::fromStdString(dir.file("corrupt.h5")), true);
  ASSERT_TRUE(wait_until([&] { return loaded_all(ws); }, 60000));
  ASSERT_EQ(ws.entries().size(), 4u);
  const auto& e = ws.entries();
  EXPECT_EQ(e[1].state, Entry::State::kFailed);
  EXPECT_NE(e[1].message.indexOf("S3"), -1) << e[1].message.toStdString();
  EXPECT_EQ(e[2].state, Entry::State::kFailed);
  EXPECT_NE(e[2].message.indexOf("another rig"), -1) << e[2].message.toStdString();
  EXPECT_EQ(e[3].state, Entry::State::kFailed);
  EXPECT_NE(e[3].message.indexOf("corrupt.h5"), -1) << e[3].message.toStdString();
  EXPECT_FALSE(next_enabled(ws));
  for (int k = 3; k >= 1; --k) ws.removeRecording(k);
  ASSERT_TRUE(next_enabled(ws)) << ws.lastMessage().toStdString();

  // Page 3: the offset is found within 2 ms.
  wizard->next();
  ASSERT_EQ(wizard->currentId(), CalibrateWorkspace::kAlignPage);
  ASSERT_TRUE(wait_until([&] { return next_enabled(ws); }, 30000));
  EXPECT_NEAR(ws.entries()[0].fields->reference_offset_s, 0.137, 0.002);
  ASSERT_TRUE(ws.entries()[0].fields->alignment.has_value());
  // An override is applied as given.
  ASSERT_TRUE(ws.setOffset(0, 0.140));
  EXPECT_DOUBLE_EQ(ws.entries()[0].fields->reference_offset_s, 0.140);
  EXPECT_FALSE(ws.entries()[0].fields->alignment.has_value());

  // A recording without motion is refused by name (and can be given by hand).
  wizard->back();
  const std::string still = simulate(dir, "static", "static", 10.0);
  ws.addRecording(
      QString::fromStdString(still + "/rig.json:" + still + "/raw.wav:" + still + "/reference.tsv"),
      true);
  ASSERT_TRUE(wait_until([&] { return loaded_all(ws); }, 60000));
  wizard->next();
  ASSERT_TRUE(wait_until([&] { return !ws.busy(); }, 30000));
  EXPECT_FALSE(next_enabled(ws));
  EXPECT_FALSE(ws.entries()[1].offset_accepted);
  EXPECT_NE(ws.entries()[1].alignment_message.indexOf("motion"), -1)
      << ws.entries()[1].alignment_message.toStdString();
  ASSERT_TRUE(ws.setOffset(1, 0.0));
  EXPECT_TRUE(next_enabled(ws));
  wizard->next();

  // Page 4: Cancel keeps the best weights so far and writes no file.
  ASSERT_TRUE(ws.startTraining("paper-gd", 1));
  ws.cancelTraining();
  ASSERT_TRUE(wait_until([&] { return ws.report() && !ws.busy(); }, 60000));
  EXPECT_TRUE(ws.report()->cancelled);
  expect_stop_reasons_in_words(ws, "best weights kept");
  if (std::filesystem::exists(dir.file("cal")))
    for (const auto& entry : std::filesystem::directory_iterator(dir.file("cal")))
      ADD_FAILURE() << "a file after a cancelled training: " << entry.path();
}

// The shell: Calibrate is the third workspace; leaving it while it records
// asks first; Apply hands the calibration to Live, which runs with it.
TEST(CalibrateWorkspace, InTheShellItRecordsAloneAndAppliesToLive) {
  const metrack::test::TempDir dir;
  metrack::ui::ShellWindow shell;
  shell.show();
  ASSERT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kCalibrate));
  QStringList modes;
  for (QAction* a : shell.modeBar()->actions()) modes << a->text();
  EXPECT_EQ(modes, QStringList({"Live", "Characterize", "Calibrate", "Review"}));
  QStringList menus;
  for (QAction* a : shell.menuBar()->actions()) menus << a->text();
  EXPECT_TRUE(menus.contains("&Calibration")) << menus.join(",").toStdString();
  CalibrateWorkspace& ws = *shell.calibrate();
  ws.setRecordFolder(QString::fromStdString(dir.file("cal")));
  ASSERT_TRUE(ws.useSimulatedRig("default", 1, false));  // real time: still recording below
  ws.wizard()->next();
  ASSERT_TRUE(ws.recordNow("gait", false, 30.0));
  QTest::qWait(2000);  // ~180 frames: enough for every pair's 27 weights
  int asked = 0;
  shell.setSwitchConfirmation([&](const QString& text) {
    EXPECT_TRUE(text.contains("Calibrate is recording")) << text.toStdString();
    return ++asked > 1;
  });
  EXPECT_FALSE(shell.switchTo(metrack::ui::ShellWindow::kLive));
  EXPECT_TRUE(ws.recordingData());
  EXPECT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kLive));
  EXPECT_FALSE(ws.acquiring());
  // The stopped recording is kept and loaded like any other.
  ASSERT_TRUE(wait_until([&] { return loaded_all(ws); }, 60000));
  ASSERT_EQ(ws.entries().size(), 1u);
  EXPECT_EQ(ws.entries()[0].state, Entry::State::kLoaded) << ws.entries()[0].message.toStdString();

  // Apply: a saved calibration goes to Live's source panel and Live runs it.
  ASSERT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kCalibrate));
  ASSERT_TRUE(ws.startTraining("lm", 2));
  ASSERT_TRUE(wait_until([&] { return ws.report() && !ws.busy(); }, 60000));
  const QString json = QString::fromStdString(dir.file("cal/c.json"));
  ASSERT_TRUE(ws.save(json, {}, "JD")) << ws.lastMessage().toStdString();
  ASSERT_TRUE(ws.applyCalibration());
  EXPECT_EQ(shell.currentIndex(), metrack::ui::ShellWindow::kLive);
  EXPECT_EQ(shell.live()->sourcePanel()->calibrationPath(), json);
  EXPECT_TRUE(shell.live()->running());
  const auto& applied = shell.live()->acquisition().calibration();
  EXPECT_TRUE(applied.applied());
  EXPECT_EQ(std::count_if(applied.pairs.begin(), applied.pairs.end(),
                          [](const auto& p) { return p.has_value(); }),
            8);
  shell.live()->stop();

  // A precise calibration: Live runs it with the causal precise estimator,
  // even when its estimator box said paper before.
  shell.live()->sourcePanel()->setEstimator("paper");
  ASSERT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kCalibrate));
  ASSERT_TRUE(ws.startTraining("lm", 2, 0.6, "precise"));
  ASSERT_TRUE(wait_until([&] { return ws.report() && !ws.busy(); }, 60000));
  const QString precise = QString::fromStdString(dir.file("cal/p.json"));
  ASSERT_TRUE(ws.save(precise, {}, "JD")) << ws.lastMessage().toStdString();
  ASSERT_TRUE(ws.applyCalibration()) << ws.lastMessage().toStdString();
  EXPECT_EQ(shell.currentIndex(), metrack::ui::ShellWindow::kLive);
  EXPECT_TRUE(shell.live()->running());
  EXPECT_EQ(shell.live()->acquisition().estimator(), metrack::estimator::Estimator::kPrecise);
  EXPECT_TRUE(shell.live()->sourcePanel()->estimator().isEmpty());
  shell.live()->stop();
}

}  // namespace
