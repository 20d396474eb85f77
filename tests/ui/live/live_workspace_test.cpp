// metrack-studio, offscreen: the simulated rig reaches every view,
// a recording is a valid session, a silent coil raises its alarm, and the
// replay of a recording shows the distances it holds. Assertions compare the
// GUI with the engine's results and the file, never with copied constants.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>

#include <gtest/gtest.h>
#include <QApplication>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QMessageBox>
#include <QTest>

#include "core/pose.h"
#include "core/rig_identity.h"
#include "core/sim/hardware.h"
#include "io/calibration_json.h"
#include "io/rig_json.h"
#include "io/device/sim_device.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/qt_wait.h"
#include "tests/support/temp_dir.h"
#include "ui/live/coil_panel.h"
#include "ui/live/distance_grid.h"
#include "ui/live/live_workspace.h"
#include "ui/live/record_dialog.h"
#include "ui/live/source_panel.h"
#include "ui/live/spectrum_view.h"
#include "ui/plots/plot_widget.h"

namespace {

using metrack::FrameResult;
using metrack::ui::LiveWorkspace;

constexpr double kShownToleranceM = 1e-3;  // the brief: the tile matches the engine within 1 mm
constexpr double kFrameRateHz = 48000.0 / 512.0;

using metrack::test::wait_until;

// The last result (and reference) the GUI took from the engine, as the
// engine handed it over: the observer sees the engine's values, the grid
// shows its own copy.
struct Observed {
  FrameResult last;
  std::vector<double> reference;
  std::int64_t count = 0;
};

void observe(LiveWorkspace& w, Observed& o) {
  w.setResultObserver([&o](const FrameResult& r, const std::vector<double>& ref) {
    o.last = r;
    o.reference = ref;
    ++o.count;
  });
}

double parse_cm(const QString& text) {
  bool ok = false;
  const double v = QString(text).remove(" cm").toDouble(&ok);
  return ok ? v / 100.0 : std::nan("");
}

// Records `seconds` of the simulated rig; returns false on failure.
bool record_sim(LiveWorkspace& w, const std::string& path, double seconds,
                const std::string& subject) {
  metrack::io::SessionMetadata m;
  m.subject = subject;
  m.task = "treadmill 1.0 m/s";
  m.operator_name = "test";
  m.notes = "GUI test";
  if (!w.startRecording(QString::fromStdString(path), m)) return false;
  QTest::qWait(static_cast<int>(1000 * seconds));
  w.stopRecording();
  return true;
}

// ---- live view -------------------------------------------------------------

TEST(LiveWorkspace, SimulatedRigFillsEveryPairPlotAndEveryViewWithTheEnginesValues) {
  LiveWorkspace w;
  w.show();
  w.tileViews();  // every live view visible: they draw only when shown
  Observed seen;
  observe(w, seen);
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  QTest::qWait(2000);
  ASSERT_TRUE(w.running());
  w.tick();  // take and draw the newest results now
  auto* grid = w.distanceGrid();
  ASSERT_EQ(grid->pairCount(), 8);
  ASSERT_TRUE(seen.last.window_full);
  EXPECT_GT(seen.count, 1.5 * kFrameRateHz);
  for (int p = 0; p < 8; ++p) {
    EXPECT_GT(grid->plottedPoints(p), 1.2 * kFrameRateHz) << p;  // ~2 s of estimates
    ASSERT_TRUE(seen.last.pairs[p].valid) << p;
    EXPECT_NEAR(grid->shownDistanceM(p), seen.last.pairs[p].distance_m, kShownToleranceM) << p;
    EXPECT_NEAR(parse_cm(grid->shownText(p)), seen.last.pairs[p].distance_m, kShownToleranceM)
        << p << " shows " << grid->shownText(p).toStdString();
    // The simulator has a reference: it is overlaid.
    ASSERT_TRUE(std::isfinite(seen.reference[p])) << p;
    EXPECT_GT(grid->plot(p)->pointCount(1), 0) << p;
  }
  // Spectra of the default channels and the health table are filled.
  EXPECT_GT(w.spectrumView()->plottedBins(0), 500);
  EXPECT_EQ(w.spectrumMonitor()->channels().size(), 3u);
  ASSERT_TRUE(wait_until([&] { return w.healthPanel()->cellText(0, 0).contains("dB"); }, 3000))
      << w.healthPanel()->cellText(0, 0).toStdString();
  // The healthy rig looks healthy (issue 9): nothing coloured as suspect or a
  // fault, although some entries have little SNR by geometry.
  EXPECT_EQ(w.healthPanel()->flaggedCells(), 0);
  // Coil currents: every coil's value is its RMS in mA from the engine's phasor.
  for (int j = 0; j < 6; ++j) {
    const double rms_ma = 1e3 * std::abs(w.coilMonitor()->reading(j).rms_a);
    EXPECT_GT(rms_ma, 1.0) << j;
    EXPECT_FALSE(w.coilPanel()->alarmShown(j)) << j;
  }
  const double engine_rms_ma = 1e3 * std::abs(seen.last.coil_current_a[0]) / std::sqrt(2.0);
  EXPECT_NEAR(w.coilMonitor()->reading(0).rms_a * 1e3, engine_rms_ma, 1e-9);
  // Status bar: frame rate near 93.75 Hz, no drops.
  ASSERT_TRUE(wait_until(
      [&] { return w.statusText().contains("frames/s") && !w.statusText().startsWith("■"); },
      1000));
  const QString status = w.statusText();
  EXPECT_TRUE(status.contains("dropped: 0 frames")) << status.toStdString();
  EXPECT_TRUE(status.contains("free: ")) << status.toStdString();
  // The simulated rig has no audio host: no latency, nothing lost.
  EXPECT_TRUE(status.contains("no audio host latency · xruns 0 in / 0 out"))
      << status.toStdString();
  w.stop();
  EXPECT_FALSE(w.running());
}

// The redraw rates the README promises (issue 15): distance plots at the
// tick rate (~30 Hz, never more), coil plots ~10 Hz, spectra ~3 Hz; and a
// view hidden behind another tab draws nothing.
TEST(LiveWorkspace, ViewsRedrawAtThePromisedRatesAndHiddenViewsNotAtAll) {
  using metrack::ui::PlotWidget;
  LiveWorkspace w;
  w.show();
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  QTest::qWait(1500);  // the spectra need a full segment first
  w.tileViews();       // every view visible
  PlotWidget* spectrum = w.spectrumView()->plot();
  PlotWidget* coil = w.coilPanel()->plot(0);
  // A view hidden (as behind another tab) takes data but draws nothing; shown
  // again, it draws at once.
  w.coilPanel()->hide();
  QTest::qWait(100);
  const int hidden_before = coil->drawCount();
  QTest::qWait(1000);
  EXPECT_EQ(coil->drawCount(), hidden_before) << "a hidden view was drawn";
  w.coilPanel()->show();
  ASSERT_TRUE(wait_until([&] { return coil->drawCount() > hidden_before; }, 1000));

  QTest::qWait(500);
  const auto counts = [&] {
    std::vector<int> c;
    for (int p = 0; p < w.distanceGrid()->pairCount(); ++p)
      c.push_back(w.distanceGrid()->plot(p)->drawCount());
    c.push_back(coil->drawCount());
    c.push_back(spectrum->drawCount());
    return c;
  };
  const std::vector<int> before = counts();
  QElapsedTimer clock;
  clock.start();
  QTest::qWait(3000);
  const std::vector<int> after = counts();
  const double s = static_cast<double>(clock.elapsed()) / 1000.0;
  const auto rate = [&](std::size_t i) { return (after[i] - before[i]) / s; };
  // A strip chart is drawn when its trace has moved by a pixel (width / 10 s
  // a second here), at least at 10 Hz, never above the 30 Hz tick.
  const double px_per_s = w.distanceGrid()->plot(0)->width() / w.distanceGrid()->windowSeconds();
  const double expected_hz = std::min(30.0, std::max(10.0, px_per_s));
  for (int p = 0; p < w.distanceGrid()->pairCount(); ++p) {
    EXPECT_LE(rate(p), 31.0) << "distance plot " << p;
    EXPECT_LE(rate(p), 1.15 * expected_hz + 1.0)
        << "distance plot " << p << ": drawn more often than its trace moves a pixel (" << px_per_s
        << " px/s)";
    EXPECT_GE(rate(p), 5.0) << "distance plot " << p;  // drawn, even on a loaded CI machine
  }
  const std::size_t c = after.size() - 2, sp = after.size() - 1;
  EXPECT_LE(rate(c), 10.5);
  EXPECT_GE(rate(c), 2.0);
  EXPECT_LE(rate(sp), 3.2);
  EXPECT_GE(rate(sp), 0.5);
  w.stop();
}

// Qt does not hide a dock behind another dock's tab (it moves it out of the
// window, and isVisible() stays true): such a view must not be drawn either,
// and must be drawn as soon as its tab is chosen.
TEST(LiveWorkspace, AViewBehindADockTabIsNotDrawnUntilItsTabIsChosen) {
  using metrack::ui::PlotWidget;
  LiveWorkspace w;
  w.show();
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  auto* coil_dock = w.findChild<QDockWidget*>("coilDock");
  auto* spectrum_dock = w.findChild<QDockWidget*>("spectrumDock");
  ASSERT_TRUE(coil_dock && spectrum_dock);
  ASSERT_TRUE(w.tabifiedDockWidgets(coil_dock).contains(spectrum_dock))
      << "the default layout puts the spectra behind the coil currents";
  coil_dock->raise();
  QTest::qWait(1500);  // the spectra need a full segment first
  PlotWidget* spectrum = w.spectrumView()->plot();
  PlotWidget* coil = w.coilPanel()->plot(0);
  EXPECT_TRUE(spectrum->isVisible()) << "Qt keeps a background tab visible";
  const int spectrum_before = spectrum->drawCount();
  const int coil_before = coil->drawCount();
  QTest::qWait(1000);
  EXPECT_EQ(spectrum->drawCount(), spectrum_before) << "drawn behind its tab";
  EXPECT_GT(coil->drawCount(), coil_before) << "the chosen tab is drawn";

  spectrum_dock->raise();
  ASSERT_TRUE(wait_until([&] { return spectrum->drawCount() > spectrum_before; }, 1000))
      << "not drawn once its tab was chosen";
  QTest::qWait(200);
  const int coil_hidden = coil->drawCount();
  QTest::qWait(1000);
  EXPECT_EQ(coil->drawCount(), coil_hidden) << "drawn behind the spectra's tab";
  w.stop();
}

// ---- recording -------------------------------------------------------------

TEST(LiveWorkspace, RecordsFiveSecondsIntoAValidSessionWithItsMetadataAndEvents) {
  metrack::test::TempDir dir;
  const std::string path = dir.file("walk.h5");
  LiveWorkspace w;
  w.show();
  ASSERT_TRUE(w.start());
  QTest::qWait(300);
  metrack::io::SessionMetadata m;
  m.subject = "P07";
  m.task = "treadmill 1.0 m/s";
  m.operator_name = "tester";
  m.notes = "five seconds";
  ASSERT_TRUE(w.startRecording(QString::fromStdString(path), m)) << w.lastError().toStdString();
  EXPECT_TRUE(w.recording());
  QTest::qWait(2500);
  w.markEvent("speed change");
  ASSERT_TRUE(wait_until([&] { return w.statusText().contains("REC 00:00:0"); }, 1000))
      << w.statusText().toStdString();
  QTest::qWait(2500);
  w.stopRecording();
  EXPECT_FALSE(w.recording());
  EXPECT_TRUE(w.running());  // the simulated rig goes on without a target

  metrack::io::SessionReader reader(path);
  EXPECT_TRUE(reader.closed_cleanly()) << reader.end_reason();
  EXPECT_NEAR(static_cast<double>(reader.frame_count()), 5.0 * kFrameRateHz,
              0.1 * 5.0 * kFrameRateHz);
  EXPECT_EQ(reader.raw_frame_count(), reader.frame_count() * 512);
  EXPECT_EQ(reader.metadata().subject, "P07");
  EXPECT_EQ(reader.metadata().task, "treadmill 1.0 m/s");
  EXPECT_EQ(reader.metadata().operator_name, "tester");
  EXPECT_EQ(reader.metadata().notes, "five seconds");
  const auto events = reader.read_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].label, "speed change");
  EXPECT_NEAR(events[0].time_s, 2.5, 0.5);
  // The log says the time the session stores (11.60 s was logged for 11.649 s).
  const QString logged = QString("Event 'speed change' at %1 s").arg(events[0].time_s, 0, 'f', 3);
  EXPECT_TRUE(w.logText().contains(logged)) << logged.toStdString() << "\n"
                                            << w.logText().toStdString();
  EXPECT_TRUE(w.logText().contains("Recording closed")) << w.logText().toStdString();

  // Never overwritten: the same name again is refused and the file stays.
  const auto size = std::filesystem::file_size(path);
  EXPECT_FALSE(w.startRecording(QString::fromStdString(path), m));
  EXPECT_NE(w.lastError().indexOf("exist"), -1) << w.lastError().toStdString();
  EXPECT_EQ(std::filesystem::file_size(path), size);
  EXPECT_FALSE(w.recording());
  EXPECT_TRUE(w.running());
  w.stop();
}

TEST(LiveWorkspace, ClosingWhileRecordingAsksFirstAndThenClosesTheSession) {
  metrack::test::TempDir dir;
  const std::string path = dir.file("closing.h5");
  auto w = std::make_unique<LiveWorkspace>();
  w->show();
  ASSERT_TRUE(w->startRecording(QString::fromStdString(path), {}));
  QTest::qWait(600);
  int asked = 0;
  w->setCloseConfirmation([&] { return ++asked > 1; });  // "no", then "yes"
  EXPECT_FALSE(w->close());
  EXPECT_TRUE(w->recording());
  EXPECT_TRUE(w->close());
  EXPECT_EQ(asked, 2);
  EXPECT_FALSE(w->recording());
  w.reset();
  metrack::io::SessionReader reader(path);
  EXPECT_TRUE(reader.closed_cleanly());
  EXPECT_GT(reader.frame_count(), 0.3 * kFrameRateHz);
}

// ---- alarms and errors -----------------------------------------------------

TEST(LiveWorkspace, ASilentCoilInTheSimulatorRaisesThatCoilsAlarm) {
  LiveWorkspace w;
  w.show();
  ASSERT_TRUE(w.start());
  auto* sim = dynamic_cast<metrack::io::SimDevice*>(w.device());
  ASSERT_NE(sim, nullptr);
  constexpr int kCoil = 4;  // A1.y
  QTest::qWait(500);
  w.tick();
  for (int j = 0; j < 6; ++j) EXPECT_FALSE(w.coilPanel()->alarmShown(j)) << j;
  sim->set_coil_current_scale(kCoil, 0.0);
  ASSERT_TRUE(wait_until([&] { return w.coilPanel()->alarmShown(kCoil); }, 3000));
  for (int j = 0; j < 6; ++j) {
    if (j == kCoil) continue;
    EXPECT_FALSE(w.coilPanel()->alarmShown(j)) << j;
  }
  EXPECT_TRUE(w.coilPanel()->bannerText().contains("A1.y open or silent"))
      << w.coilPanel()->bannerText().toStdString();
  EXPECT_LT(w.coilMonitor()->reading(kCoil).rms_a, 1e-3);
  ASSERT_TRUE(wait_until([&] { return w.statusText().contains("COIL ALARM: A1.y"); }, 1000))
      << w.statusText().toStdString();
  EXPECT_TRUE(w.logText().contains("A1.y open or silent"));
  // Back on: the alarm clears.
  sim->set_coil_current_scale(kCoil, 1.0);
  EXPECT_TRUE(wait_until([&] { return !w.coilPanel()->alarmShown(kCoil); }, 3000));
  w.stop();
}

TEST(LiveWorkspace, AnErrorFromStartingASourceAppearsInADialogAndTheLog) {
  LiveWorkspace w;
  w.show();
  w.sourcePanel()->setKind(metrack::ui::SourcePanel::kReplay);
  w.sourcePanel()->setReplay("/nonexistent/walk.h5", false);
  EXPECT_FALSE(w.start());
  EXPECT_FALSE(w.running());
  EXPECT_TRUE(w.lastError().contains("no such file")) << w.lastError().toStdString();
  EXPECT_TRUE(w.logText().contains("ERROR: Cannot open the source")) << w.logText().toStdString();
  bool dialog = false;
  for (auto* box : w.findChildren<QMessageBox*>())
    dialog |= box->isVisible() && box->text().contains("no such file");
  EXPECT_TRUE(dialog);
}

TEST(LiveWorkspace, ACalibrationFileIsAppliedLiveAndStoredInTheRecording) {
  metrack::test::TempDir dir;
  // Weights for one pair only: that pair's phases then come from the
  // calibration, every other pair stays uncalibrated (phases from the data).
  metrack::io::CalibrationFile cal;
  cal.method = "lm";
  cal.pairs["A0-S0"].calibration.weights = metrack::identity_weights();
  const std::string cal_path = dir.file("cal.json");
  metrack::io::write_calibration_file(cal_path, cal);
  LiveWorkspace w;
  w.show();
  w.sourcePanel()->setCalibrationPath(QString::fromStdString(cal_path));
  Observed o;
  observe(w, o);
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  EXPECT_TRUE(w.logText().contains("calibrated with " + QString::fromStdString(cal_path)))
      << w.logText().toStdString();
  ASSERT_TRUE(wait_until([&] { return o.count > 20 && o.last.window_full; }, 5000));
  EXPECT_EQ(o.last.pairs[0].phase_source, metrack::PhaseSource::kCalibration);
  for (std::size_t p = 1; p < o.last.pairs.size(); ++p)
    EXPECT_EQ(o.last.pairs[p].phase_source, metrack::PhaseSource::kData) << p;
  const std::string path = dir.file("cal-session.h5");
  ASSERT_TRUE(record_sim(w, path, 1.0, "P01")) << w.lastError().toStdString();
  w.stop();
  std::ifstream in(cal_path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(metrack::io::SessionReader(path).layout().calibration_json, text);

  // A calibration whose pairs the rig does not have is refused by name.
  cal.pairs["A7-S9"] = cal.pairs["A0-S0"];
  const std::string bad = dir.file("bad.json");
  metrack::io::write_calibration_file(bad, cal);
  w.sourcePanel()->setCalibrationPath(QString::fromStdString(bad));
  EXPECT_FALSE(w.start());
  EXPECT_TRUE(w.lastError().contains("A7-S9")) << w.lastError().toStdString();
}

// The Estimator box: precise runs the causal precise estimator live (the
// pipeline's slope fit, results 53 ms later), says so, and the recording
// stores it; a bad combination (paper with a precise calibration) is refused
// by name.
TEST(LiveWorkspace, ThePreciseEstimatorRunsLiveAndIsStoredInTheRecording) {
  metrack::test::TempDir dir;
  LiveWorkspace w;
  w.show();
  w.sourcePanel()->setEstimator("precise");
  Observed o;
  observe(w, o);
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  EXPECT_TRUE(w.logText().contains("precise estimator")) << w.logText().toStdString();
  ASSERT_TRUE(wait_until([&] { return o.count > 20 && o.last.pairs[0].valid; }, 5000));
  EXPECT_NE(std::abs(o.last.pairs[0].ratio_fit[0]), 0.0);  // the slope fit runs
  EXPECT_TRUE(w.statusText().contains("precise estimator")) << w.statusText().toStdString();
  const std::string path = dir.file("precise.h5");
  ASSERT_TRUE(record_sim(w, path, 1.0, "P01")) << w.lastError().toStdString();
  w.stop();
  EXPECT_EQ(metrack::io::SessionReader(path).layout().estimator, "precise");

  metrack::io::CalibrationFile cal;
  cal.method = "lm";
  cal.estimator = "precise";
  cal.pairs["A0-S0"].calibration.weights = metrack::identity_weights();
  const std::string cal_path = dir.file("precise.json");
  metrack::io::write_calibration_file(cal_path, cal);
  w.sourcePanel()->setCalibrationPath(QString::fromStdString(cal_path));
  w.sourcePanel()->setEstimator("paper");
  EXPECT_FALSE(w.start());
  EXPECT_TRUE(w.lastError().contains("trained with --estimator precise"))
      << w.lastError().toStdString();
  w.sourcePanel()->setEstimator({});
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  EXPECT_EQ(w.acquisition().estimator(), metrack::estimator::Estimator::kPrecise);
  w.stop();
}

// Issue 9: a calibration of another rig was applied silently; an empty file
// showed its name while the log said "uncalibrated".
TEST(LiveWorkspace, AnotherRigsCalibrationIsAskedAboutAndAnEmptyOneRefused) {
  metrack::test::TempDir dir;
  metrack::io::CalibrationFile cal;
  cal.pairs["A0-S0"].calibration.weights = metrack::identity_weights();
  cal.rig_fingerprint = "fnv1a64:0000000000000000";  // not the simulated rig
  const std::string other = dir.file("other.json");
  metrack::io::write_calibration_file(other, cal);
  LiveWorkspace w;
  w.show();
  QStringList asked;
  bool answer = false;
  w.setQuestionHandler([&](const QString& title, const QString& text) {
    asked << title + ": " + text;
    return answer;
  });
  w.sourcePanel()->setCalibrationPath(QString::fromStdString(other));
  EXPECT_FALSE(w.start());  // answered no
  ASSERT_EQ(asked.size(), 1);
  EXPECT_TRUE(asked[0].contains("was trained on another rig")) << asked[0].toStdString();
  EXPECT_FALSE(w.running());
  answer = true;
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  EXPECT_EQ(asked.size(), 2);
  EXPECT_TRUE(w.logText().contains("calibrated with " + QString::fromStdString(other)));
  w.stop();
  std::ofstream(dir.file("empty.json")).flush();
  w.sourcePanel()->setCalibrationPath(QString::fromStdString(dir.file("empty.json")));
  EXPECT_FALSE(w.start());
  EXPECT_TRUE(w.lastError().contains("empty.json: empty file")) << w.lastError().toStdString();
  EXPECT_EQ(asked.size(), 2);
}

// The carrier phases ("characterized sensors") are knowledge about the same
// hardware: a calibration trained on the rig without them applies without a
// question, and one of another rig that is declined leaves Live as it was.
TEST(LiveWorkspace, TheSameRigWithItsPhasesIsNotAnotherRigAndADeclinedOneChangesNothing) {
  metrack::test::TempDir dir;
  LiveWorkspace w;
  w.show();
  QStringList asked;
  bool answer = false;
  w.setQuestionHandler([&](const QString& title, const QString& text) {
    asked << title + ": " + text;
    return answer;
  });
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  const metrack::Rig plain = w.acquisition().source().rig;
  ASSERT_FALSE(plain.sensors[0].elements[0].carrier_phase_rad.has_value());
  w.stop();
  metrack::io::CalibrationFile cal;
  cal.pairs["A0-S0"].calibration.weights = metrack::identity_weights();
  cal.rig_fingerprint = metrack::rig_fingerprint(plain);
  cal.rig_hardware = metrack::rig_hardware_fields(plain);
  const std::string same = dir.file("same.json");
  metrack::io::write_calibration_file(same, cal);
  w.sourcePanel()->setCharacterizedSensors(true);
  ASSERT_TRUE(w.applyCalibration(QString::fromStdString(same))) << w.lastError().toStdString();
  EXPECT_TRUE(asked.isEmpty()) << asked.join("\n").toStdString();
  ASSERT_TRUE(w.acquisition().source().rig.sensors[0].elements[0].carrier_phase_rad.has_value());
  EXPECT_TRUE(w.running());
  // Another rig's (one element's sensitivity differs), answered No: the same
  // calibration, still running; the question named what differs.
  metrack::Rig other = plain;
  other.sensors[1].elements[0].sensitivity_v_per_t *= 1.1;
  cal.rig_fingerprint = metrack::rig_fingerprint(other);
  cal.rig_hardware = metrack::rig_hardware_fields(other);
  const std::string foreign = dir.file("foreign.json");
  metrack::io::write_calibration_file(foreign, cal);
  EXPECT_FALSE(w.applyCalibration(QString::fromStdString(foreign)));
  ASSERT_EQ(asked.size(), 1);
  EXPECT_TRUE(asked[0].contains("element S1.x sensitivity_v_per_t")) << asked[0].toStdString();
  EXPECT_TRUE(w.running());
  EXPECT_EQ(w.sourcePanel()->calibrationPath(), QString::fromStdString(same));
  EXPECT_TRUE(w.logText().contains("Kept the calibration " + QString::fromStdString(same)))
      << w.logText().toStdString();
  w.stop();
}

// Review's "Play from here" is one run of Live: Live's source panel, its
// calibration and estimator stay chosen, and the next Start runs them; the
// calibration Live ran with is there again after a restart.
TEST(LiveWorkspace, PlayFromHereLeavesLivesOwnSourceAndCalibrationChosen) {
  metrack::test::TempDir dir;
  const std::string session = dir.file("played.h5");
  metrack::io::CalibrationFile cal;
  cal.estimator = "precise";
  cal.pairs["A0-S0"].calibration.weights = metrack::identity_weights();
  const std::string cal_path = dir.file("cal.json");
  metrack::io::write_calibration_file(cal_path, cal);
  {
    LiveWorkspace w;
    w.show();
    ASSERT_TRUE(w.start());
    ASSERT_TRUE(record_sim(w, session, 2.0, "P01")) << w.lastError().toStdString();
    w.stop();
    w.sourcePanel()->setCalibrationPath(QString::fromStdString(cal_path));
    w.sourcePanel()->setEstimator("precise");
    ASSERT_TRUE(w.playSession(QString::fromStdString(session), 0.5)) << w.lastError().toStdString();
    EXPECT_TRUE(w.playingSession());
    EXPECT_EQ(w.acquisition().source().label.find("played.h5") != std::string::npos, true)
        << w.acquisition().source().label;
    EXPECT_EQ(w.sourcePanel()->kind(), metrack::ui::SourcePanel::kSimulated);
    EXPECT_EQ(w.sourcePanel()->calibrationPath(), QString::fromStdString(cal_path));
    EXPECT_EQ(w.sourcePanel()->estimator(), QString("precise"));
    w.stop();
    ASSERT_TRUE(w.start()) << w.lastError().toStdString();
    EXPECT_FALSE(w.playingSession());
    EXPECT_EQ(w.acquisition().source().label.find("played.h5"), std::string::npos);
    EXPECT_TRUE(w.acquisition().calibration().applied());
    EXPECT_EQ(w.acquisition().calibration().origin, cal_path);
    w.stop();
    w.close();
  }
  LiveWorkspace again;
  again.show();
  EXPECT_EQ(again.sourcePanel()->calibrationPath(), QString::fromStdString(cal_path));
  EXPECT_EQ(again.sourcePanel()->estimator(), QString("precise"));
  // Leave the settings as the other tests expect them: no calibration.
  again.sourcePanel()->setCalibrationPath({});
  again.sourcePanel()->setEstimator({});
  again.close();
}

// File > Save rig as…: the simulated rig, stopped or running, as a rig file
// that reads back as the same rig; an existing file is not replaced unasked.
TEST(LiveWorkspace, SaveRigAsWritesTheRigLiveRuns) {
  metrack::test::TempDir dir;
  LiveWorkspace w;
  w.show();
  const QString path = QString::fromStdString(dir.file("my-rig.json"));
  ASSERT_TRUE(w.saveRigAs(path)) << w.lastError().toStdString();
  ASSERT_TRUE(w.start());
  const metrack::Rig running = w.acquisition().source().rig;
  w.stop();
  const metrack::Rig saved = metrack::io::read_rig_file(path.toStdString());
  EXPECT_EQ(metrack::rig_fingerprint(saved), metrack::rig_fingerprint(running));
  EXPECT_EQ(saved.pair_count(), running.pair_count());
  std::ofstream(dir.file("mine.json")) << "{\"my\": 1}\n";
  EXPECT_FALSE(w.saveRigAs(QString::fromStdString(dir.file("mine.json"))));
  EXPECT_TRUE(w.lastError().contains("mine.json")) << w.lastError().toStdString();
  std::ifstream in(dir.file("mine.json"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{\"my\": 1}\n");
}

// A replayed session that is damaged fails at once with one message (issue 9).
TEST(LiveWorkspace, ADamagedSessionIsRefusedWithItsReason) {
  metrack::test::TempDir dir;
  const std::string path = dir.file("flipped.h5");
  {
    LiveWorkspace w;
    w.show();
    ASSERT_TRUE(record_sim(w, path, 0.5, "P01")) << w.lastError().toStdString();
    w.stop();
  }
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(31);
  const char c = static_cast<char>(f.get() ^ 1);
  f.seekp(31);
  f.put(c);
  f.close();
  LiveWorkspace w;
  w.show();
  w.sourcePanel()->setKind(metrack::ui::SourcePanel::kReplay);
  w.sourcePanel()->setReplay(QString::fromStdString(path), false);
  QElapsedTimer t;
  t.start();
  EXPECT_FALSE(w.start());
  EXPECT_LT(t.elapsed(), 10000);  // a hang guard
  EXPECT_TRUE(w.lastError().contains("truncated or damaged")) << w.lastError().toStdString();
}

// Characterized sensors give every pair a full relative pose, shown live.
TEST(LiveWorkspace, ThePoseViewShowsTheEnginesPoseWhereThePhasesAreAbsolute) {
  LiveWorkspace w;
  w.show();
  w.sourcePanel()->setCharacterizedSensors(true);
  Observed o;
  observe(w, o);
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  w.findChild<QDockWidget*>("poseDock")->raise();
  ASSERT_TRUE(wait_until([&] { return w.posePanel()->posedPairs() > 0; }, 5000));
  w.stop();
  // The view formats a result's pose: position in cm (the wiring is above).
  w.posePanel()->show(o.last);
  int checked = 0;
  for (int p = 0; p < 8; ++p) {
    const auto& r = o.last.pairs[static_cast<std::size_t>(p)];
    EXPECT_EQ(r.phase_source, metrack::PhaseSource::kRig) << p;
    if (!(r.valid && r.pose_valid)) continue;
    const Eigen::Vector3d pos = metrack::hemisphere_position(r.pose);
    EXPECT_NEAR(w.posePanel()->cellText(p, 2).toDouble(), 100.0 * pos(0), 0.051) << p;
    EXPECT_NEAR(w.posePanel()->cellText(p, 4).toDouble(), 100.0 * pos(2), 0.051) << p;
    // The pose's quality comes with the engine's result (formatting: pose_panel_test.cpp).
    EXPECT_TRUE(r.pose_quality.valid) << p;
    EXPECT_NE(w.posePanel()->cellText(p, 9), "—") << p;
    ++checked;
  }
  EXPECT_GT(checked, 0);
  // Without characterized sensors the view says why there is none.
  w.sourcePanel()->setCharacterizedSensors(false);
  ASSERT_TRUE(w.start());
  ASSERT_TRUE(wait_until([&] { return o.count > 20 && o.last.window_full; }, 5000));
  QTest::qWait(200);
  w.stop();
  EXPECT_EQ(w.posePanel()->posedPairs(), 0);
  EXPECT_EQ(w.posePanel()->cellText(0, 0), "from the data: no pose");
}

TEST(LiveWorkspace, ADeviceThatFailsWhileRunningIsReportedAndClosesTheRecording) {
  metrack::test::TempDir dir;
  const std::string path = dir.file("failing.h5");
  LiveWorkspace w;
  w.show();
  w.sourcePanel()->setSimFailAfter(1.0);
  ASSERT_TRUE(w.startRecording(QString::fromStdString(path), {}));
  ASSERT_TRUE(wait_until([&] { return w.logText().contains("ERROR: Acquisition stopped"); }, 5000))
      << w.logText().toStdString();
  EXPECT_FALSE(w.running());
  EXPECT_FALSE(w.recording());
  const metrack::io::SessionReader reader(path);
  EXPECT_FALSE(reader.end_reason().empty());
  EXPECT_EQ(w.lastError().toStdString(),
            reader.end_reason());  // the engine's message, in the dialog
}

// The Stop button stops off the GUI thread (carriers fade out, the session is
// closed and fsynced): the GUI goes on, and the timer notices the end.
TEST(LiveWorkspace, TheStopButtonDoesNotBlockAndClosesTheRecording) {
  metrack::test::TempDir dir;
  const std::string path = dir.file("stop-button.h5");
  LiveWorkspace w;
  w.show();
  ASSERT_TRUE(w.startRecording(QString::fromStdString(path), {}));
  QTest::qWait(500);
  w.requestStop();
  EXPECT_TRUE(w.stopping() || !w.recording());
  ASSERT_TRUE(wait_until([&] { return !w.stopping() && !w.recording(); }, 5000));
  EXPECT_FALSE(w.running());
  EXPECT_TRUE(w.logText().contains("Recording closed: " + QString::fromStdString(path)))
      << w.logText().toStdString();
  EXPECT_TRUE(metrack::io::SessionReader(path).closed_cleanly());
}

// ---- replay ----------------------------------------------------------------

TEST(LiveWorkspace, ReplayingARecordedSessionShowsTheDistancesItHolds) {
  metrack::test::TempDir dir;
  const std::string path = dir.file("replay-me.h5");
  LiveWorkspace w;
  w.show();
  ASSERT_TRUE(w.start());
  ASSERT_TRUE(w.startRecording(QString::fromStdString(path), {})) << w.lastError().toStdString();
  QTest::qWait(1500);
  w.markEvent("turn");
  QTest::qWait(1500);
  w.stopRecording();
  w.stop();

  Observed seen;
  std::map<std::int64_t, std::vector<double>> shown;  // end sample -> distances the GUI got
  w.setResultObserver([&](const FrameResult& r, const std::vector<double>& ref) {
    seen.last = r;
    seen.reference = ref;
    if (!r.window_full) return;
    auto& d = shown[r.end];
    for (const auto& p : r.pairs) d.push_back(p.valid ? p.distance_m : std::nan(""));
  });
  w.sourcePanel()->setKind(metrack::ui::SourcePanel::kReplay);
  w.sourcePanel()->setReplay(QString::fromStdString(path), /*real_time=*/false);
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  // The replay ends by itself; the window notices on its next tick.
  ASSERT_TRUE(wait_until([&] { return w.logText().contains("Source ended: end of input"); }, 20000))
      << w.logText().toStdString();
  EXPECT_FALSE(w.running());
  // The session's own event is marked as the replay passes it.
  const auto recorded_events = metrack::io::SessionReader(path).read_events();
  ASSERT_EQ(recorded_events.size(), 1u);
  EXPECT_TRUE(w.logText().contains(
      QString("Recorded event 'turn' at %1 s").arg(recorded_events[0].time_s, 0, 'f', 2)))
      << w.logText().toStdString();

  const auto data = metrack::io::SessionReader(path).read_all();
  std::map<std::int64_t, std::size_t> row;
  for (std::size_t k = 0; k < data.end_sample.size(); ++k) row[data.end_sample[k]] = k;
  ASSERT_GT(shown.size(), 10u);
  int compared = 0;
  for (const auto& [end, d] : shown) {
    ASSERT_TRUE(row.count(end)) << end;
    const std::size_t k = row[end];
    for (std::size_t p = 0; p < d.size(); ++p) {
      const double in_file = data.distance_m[p][k];
      if (std::isnan(in_file)) {
        EXPECT_TRUE(std::isnan(d[p])) << end << " " << p;
        continue;
      }
      ASSERT_NEAR(d[p], in_file, 1e-9) << "end " << end << " pair " << p;
      ++compared;
    }
  }
  EXPECT_GT(compared, 50);
  // What the tiles show at the end is the file's row at that end sample.
  const std::size_t last = row.at(seen.last.end);
  for (int p = 0; p < 8; ++p) {
    const double in_file = data.distance_m[p][last];
    if (std::isnan(in_file)) continue;
    EXPECT_NEAR(w.distanceGrid()->shownDistanceM(p), in_file, kShownToleranceM) << p;
    EXPECT_NEAR(parse_cm(w.distanceGrid()->shownText(p)), in_file, kShownToleranceM) << p;
    // The session's reference comes back with the replay.
    EXPECT_NEAR(seen.reference[p], data.reference_distance_m[p][last], 1e-12) << p;
  }
}

}  // namespace

// One QApplication for the whole program, destroyed before Qt's own statics
// (a function-local static one crashes at exit).
int main(int argc, char** argv) {
  // GUI tests run without a display unless one is asked for explicitly, and
  // keep their settings (dock layout) out of the user's.
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  metrack::test::TempDir config;
  qputenv("XDG_CONFIG_HOME", QByteArray::fromStdString(config.path().string()));
  QApplication application(argc, argv);
  QApplication::setOrganizationName("metrack-test");
  QApplication::setApplicationName("metrack-studio-test");
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
