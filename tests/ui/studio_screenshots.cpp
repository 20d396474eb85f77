// Writes the README's screenshots of metrack-studio (not a test): runs the
// simulated rig for a while, then grabs each main view at 1366 x 768 (the
// laptop size labs have most; docs/dev/decisions/0043-layout-at-lab-screen-sizes.md).
//   DISPLAY=:99 studio_screenshots OUT_DIR [calibrate]   (or QT_QPA_PLATFORM=offscreen)
// A second argument picks one set: "calibrate" / "review": those workspaces; "wiring": the
// wiring check's dialog; "compare": two visits compared and its PDF page; "pose": the Live
// workspace's Pose view at 1366 x 768; "knee": Review's Knee angles tab and the report's first page
// with a static trial; "lsl": Live streaming to LSL (sockets: run it in a private network
// namespace, tests/support/in_private_netns.sh).
#include <QApplication>
#include <QComboBox>
#include <QDialog>
#include <QDir>
#include <QDockWidget>
#include <QImage>
#include <QPainter>
#include <QPixmap>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTabWidget>
#include <QTest>
#include <QWizard>

#include <cstdio>
#include <fstream>
#include <string>

#include "io/device/sim_device.h"
#include "io/export/clinician_report.h"
#include "io/jobs/record.h"
#include "io/jobs/simulate.h"
#include "io/rig_json.h"
#include "io/simulate_options.h"
#include "tests/support/qt_wait.h"
#include "tests/support/reference_shift.h"
#include "tests/support/sim_session.h"
#include "ui/calibrate/calibrate_workspace.h"
#include "ui/characterize/bench_setup_panel.h"
#include "ui/characterize/characterize_workspace.h"
#include "ui/live/live_workspace.h"
#include "ui/live/pose_panel.h"
#include "ui/live/source_panel.h"
#include "ui/live/record_dialog.h"
#include "ui/live/wiring_dialog.h"
#include "ui/report/report_compare.h"
#include "ui/review/compare_dialog.h"
#include "ui/report/report_renderer.h"
#include "ui/review/knee_angles_tab.h"
#include "ui/review/review_workspace.h"
#include "ui/review/stride_event_editor.h"
#include "ui/shell/shell_window.h"

namespace {

using metrack::test::shift_reference;

void show_only(metrack::ui::LiveWorkspace& w, const QString& name) {
  for (const char* d : {"distanceDock", "spectrumDock", "coilDock", "healthDock", "rigDock"}) {
    QDockWidget* dock = w.dock(d);
    dock->setVisible(name == d);
  }
  w.dock("sourceDock")->show();
  w.dock("logDock")->setVisible(name != "rigDock");
  if (name == "rigDock") w.dock("rigDock")->raise();
  QTest::qWait(1200);  // a few redraws of the live views
}

bool save(QWidget& widget, const QString& path) {
  const bool ok = widget.grab().save(path);
  qInfo("%s %s", ok ? "wrote" : "FAILED", qPrintable(path));
  return ok;
}

using metrack::test::wait_until;  // (predicate, timeout in ms)

// The shell and the Characterize workspace: averaging, the fit with its
// Figure-3 overlay, and the queue of a whole sensor.
bool characterize_shots(const QString& out, const QString& work) {
  using metrack::ui::CharacterizeWorkspace;
  metrack::ui::ShellWindow shell;
  shell.resize(1366, 768);
  shell.show();
  shell.switchTo(metrack::ui::ShellWindow::kLive);
  if (!shell.live()->start()) return false;
  QTest::qWait(3000);
  bool ok = save(shell, out + "/shell-live.png");
  shell.switchTo(metrack::ui::ShellWindow::kCharacterize);
  CharacterizeWorkspace* ws = shell.characterize();
  ws->setRecordFolder(work + "/sessions");
  // A rig to compare with: the simulated rig's Table A1 values.
  metrack::io::SimulateOptions sim;
  sim.duration_s = 1.0;
  sim.out_dir = (work + "/rig").toStdString();
  metrack::io::run_simulate(sim);
  ws->openRig(work + "/rig/rig.json");
  ws->queueElements({"S1-X", "S1-Y", "S1-Z"});
  ws->setupPanel()->setSimulated("S1-X", 1, false);  // real time, as on a bench
  if (!ws->start()) return false;
  QTest::qWait(11000);
  ok &= save(shell, out + "/characterize-averaging.png");
  ws->stopAndFit();
  if (!wait_until([&] { return !ws->fitting(); }, 30000)) return false;
  QTest::qWait(300);
  ok &= save(shell, out + "/characterize-fit.png");
  // The rest of the sensor as fast as the averaging goes.
  for (const char* element : {"S1-Y", "S1-Z"}) {
    ws->setupPanel()->setSimulated(element, 1, true);
    if (!ws->start()) return false;
    wait_until([&] { return ws->lastStatus() && ws->lastStatus()->seconds >= 30.0; }, 60000);
    ws->stopAndFit();
    wait_until([&] { return !ws->fitting(); }, 30000);
  }
  QTest::qWait(300);
  ws->dock("queueDock")->raise();
  ok &= save(shell, out + "/characterize-queue.png");
  return ok;
}

// The Calibrate workspace: every page of the wizard on the simulated rig.
bool calibrate_shots(const QString& out, const QString& work) {
  using metrack::ui::CalibrateWorkspace;
  metrack::ui::ShellWindow shell;
  shell.resize(1366, 768);
  shell.show();
  shell.switchTo(metrack::ui::ShellWindow::kCalibrate);
  CalibrateWorkspace* ws = shell.calibrate();
  ws->setRecordFolder(work + "/calibration");
  ws->useSimulatedRig("default", 1, false);
  QTest::qWait(300);
  bool ok = save(shell, out + "/calibrate-1-rig.png");
  ws->wizard()->next();
  const auto settled = [&] { return wait_until([&] { return !ws->busy(); }, 120000); };
  // A wand recording in real time, its coverage growing.
  ws->recordNow("wand", false, 12.0, "A0-S1");
  QTest::qWait(8000);
  ok &= save(shell, out + "/calibrate-2-collect-recording.png");
  settled();
  ws->useSimulatedRig("default", 1, true);  // the rest faster than real time
  for (const bool validation : {false, false, true}) {
    ws->recordNow("gait", validation, 30.0);
    settled();
  }
  // An audio recording whose optical reference runs 137 ms late.
  metrack::io::SimulateOptions sim;
  sim.duration_s = 30.0;
  sim.seed = 9;
  sim.out_dir = (work + "/mocap").toStdString();
  metrack::io::run_simulate(sim);
  shift_reference(sim.out_dir + "/reference.tsv", sim.out_dir + "/reference-late.tsv", -0.137);
  ws->addRecording(QString::fromStdString(sim.out_dir + "/rig.json:" + sim.out_dir +
                                          "/raw.wav:" + sim.out_dir + "/reference-late.tsv"),
                   true);
  settled();
  QTest::qWait(300);
  ok &= save(shell, out + "/calibrate-2-collect.png");
  ws->wizard()->next();
  settled();
  if (auto* table = ws->findChild<QTableWidget*>("calibrationAlignment")) table->selectRow(4);
  QTest::qWait(300);
  ok &= save(shell, out + "/calibrate-3-align.png");
  ws->wizard()->next();
  ws->startTraining("paper-gd", 2);
  settled();
  QTest::qWait(300);
  ok &= save(shell, out + "/calibrate-4-train.png");
  ws->wizard()->next();
  QTest::qWait(300);
  ok &= save(shell, out + "/calibrate-5-results.png");
  ws->wizard()->next();
  ws->save(work + "/calibration/calibration.json", work + "/calibration/calibration-set.h5", "JD");
  QTest::qWait(300);
  ok &= save(shell, out + "/calibrate-6-save.png");
  return ok;
}

// The Review workspace on a 60 s simulated walking session (raw samples
// kept, so that it can be played from any point): the range, its gait
// parameters and two annotations; then "Play from here" in Live, and the
// clinician report's preview.
bool review_shots(const QString& out, const QString& work) {
  const std::string session = (work + "/review-walk.h5").toStdString();
  metrack::test::record_sim_session({.path = session,
                                     .seconds = 60,
                                     .raw = true,
                                     .subject = "P01",
                                     .task = "treadmill walk 1 m/s",
                                     .operator_name = "JD"});
  metrack::ui::ShellWindow shell;
  shell.resize(1366, 768);
  shell.show();
  shell.switchTo(metrack::ui::ShellWindow::kReview);
  metrack::ui::ReviewWorkspace* ws = shell.review();
  if (!ws->openSession(QString::fromStdString(session))) return false;
  ws->addAnnotation("speed checked: 1.0 m/s", 12.0, 0.0);
  ws->addAnnotation("subject looked at the handrail", 24.5, 3.0);
  ws->setRange(20.0, 30.0);
  ws->computeGait();
  QTest::qWait(500);
  bool ok = save(shell, out + "/review.png");

  ws->previewReport();
  QDialog* preview = nullptr;
  for (int k = 0; k < 200 && !preview; ++k) {
    QTest::qWait(50);
    preview = ws->findChild<QDialog*>("reportPreview");
  }
  if (preview) {
    preview->resize(900, 768);
    QTest::qWait(300);
    ok &= preview->grab().save(out + "/report-preview.png");
    preview->close();
  } else {
    ok = false;
  }

  ws->setRange(24.0, 30.0);
  ws->playFromRangeStart();
  QTest::qWait(2500);
  ok &= save(shell, out + "/review-play.png");
  shell.live()->stop();

  // Stride events edited by hand, at the smallest screen the studio is laid out for: one
  // left event moved, one right event deleted, one added (not saved: the sidecar stays).
  shell.switchTo(metrack::ui::ShellWindow::kReview);
  shell.resize(1366, 768);
  ws->setRange(20.0, 30.0);
  metrack::ui::StrideEventEditor* ed = ws->strideEditor();
  if (auto* tabs = ed->parentWidget() ? ed->parentWidget()->parentWidget() : nullptr)
    if (auto* t = qobject_cast<QTabWidget*>(tabs)) t->setCurrentWidget(ed);
  ws->computeGait();
  const auto left = ed->events(metrack::gait::Leg::kLeft);
  const auto right = ed->events(metrack::gait::Leg::kRight);
  if (left.size() > 4 && right.size() > 6) {
    ed->moveEvent(metrack::gait::Leg::kLeft, left[3], left[3] + 0.2);
    ed->deleteEvent(metrack::gait::Leg::kRight, right[2]);
    ed->addEvent(metrack::gait::Leg::kRight, 0.5 * (right[5] + right[6]));
  } else {
    ok = false;
  }
  QTest::qWait(500);
  ok &= save(shell, out + "/review-stride-events.png");
  shell.resize(1600, 1000);
  return ok;
}

// Two visits of one subject (1.0 and then 1.2 m/s) compared at 1366 x 768, and the PDF's
// comparison page.
bool compare_shots(const QString& out, const QString& work) {
  QStringList visits;
  for (const auto& [name, speed] : {std::pair{"visit-1.h5", 1.0}, {"visit-2.h5", 1.2}}) {
    metrack::io::RecordOptions o;
    o.source.kind = metrack::io::SourceKind::kSimulated;
    o.source.fast = true;
    o.source.simulation.scenario = "gait";
    o.source.simulation.speed_m_per_s = speed;
    o.source.simulation.duration_s = 3600;
    o.duration_s = 45;
    o.raw = false;
    o.metadata.subject = "P01";
    o.metadata.task = "treadmill walk " + std::to_string(speed).substr(0, 3) + " m/s";
    o.out_path = (work + "/" + name).toStdString();
    if (!metrack::io::run_record(o).closed_cleanly) return false;
    visits << QString::fromStdString(o.out_path);
  }
  metrack::ui::CompareDialog dialog(visits);
  dialog.resize(1366, 768);
  dialog.show();
  if (!dialog.compare()) return false;
  QTest::qWait(400);
  bool ok = save(dialog, out + "/compare-visits.png");
  const QImage page = metrack::ui::render_compare_page(*dialog.result(), 1240);
  ok &= page.save(out + "/report-compare.png");
  qInfo("wrote %s", qPrintable(out + "/report-compare.png"));
  return ok;
}

// The wiring check's dialog at 1366 x 768: the simulated rig with its own rig file (agrees),
// then with two shunt inputs crossed in the rig file (the swap named).
bool wiring_shots(const QString& out_dir, const QString& work) {
  const QString out = QDir(out_dir).absolutePath();
  const QString cwd = QDir::currentPath();
  metrack::io::SimDeviceOptions d;
  d.simulation = metrack::io::simulation_config(metrack::io::SimulateOptions{});
  metrack::Rig rig = metrack::io::SimDevice(d).rig();
  bool ok = true;
  for (const bool crossed : {false, true}) {
    metrack::io::CheckWiringOptions o;
    o.source.kind = metrack::io::SourceKind::kSimulated;
    if (crossed) {
      std::swap(rig.actuators[0].coils[1].current_channel,
                rig.actuators[1].coils[1].current_channel);
      QDir::setCurrent(work);  // the dialog names the rig as given: "rig-crossed.json"
      o.source.rig_path = "rig-crossed.json";
      metrack::io::write_rig_file(o.source.rig_path, rig);
    }
    metrack::ui::WiringDialog dialog(o);
    dialog.resize(1366, 768);
    dialog.show();
    if (!wait_until([&] { return dialog.done(); }, 60000)) return false;
    QTest::qWait(300);
    ok &= save(dialog, out + (crossed ? "/wiring-check-swap.png" : "/wiring-check.png"));
  }
  QDir::setCurrent(cwd);
  return ok;
}

// The Pose view at 1366 x 768: characterized sensors (absolute phases), every pair's pose with
// its bound and error estimate.
bool pose_shots(const QString& out_dir) {
  metrack::ui::LiveWorkspace w;
  w.resize(1366, 768);
  w.show();
  w.sourcePanel()->setCharacterizedSensors(true);
  if (!w.start()) {
    std::fprintf(stderr, "pose: the simulated rig does not start: %s\n", qPrintable(w.lastError()));
    return false;
  }
  w.dock("poseDock")->raise();  // a hidden view is not updated
  if (!wait_until([&] { return w.posePanel()->posedPairs() > 0; }, 20000)) {
    std::fprintf(stderr, "pose: no pair posed within 20 s\n");
    return false;
  }
  QTest::qWait(2000);
  const bool ok = save(w, QDir(out_dir).absolutePath() + "/pose.png");
  w.stop();
  return ok;
}

// Live at 1366 x 768 streaming to LSL (the status bar's label, the toolbar's toggle on).
// It serves sockets: run it in a private network namespace,
//   tests/support/in_private_netns.sh build/tests/ui/studio_screenshots OUT lsl
bool lsl_shots(const QString& out) {
  metrack::ui::LiveWorkspace w;
  w.resize(1366, 768);
  w.show();
  w.lslControl()->setEnabled(true);
  if (!w.start() || !w.lslControl()->streaming()) return false;
  QTest::qWait(3000);
  w.tick();
  const bool ok = save(w, out + "/live-lsl.png");
  w.stop();
  return ok;
}

// A static trial and a 60 s walk of one simulated subject (characterized
// sensors, noise-only hardware: docs/results/knee-angles.md), at 1366 x 768:
// the Knee angles tab of a 20 s range, and page 1 of its report.
bool knee_shots(const QString& out, const QString& work) {
  const auto record = [&](const std::string& scenario, const std::string& task, double s) {
    metrack::io::RecordOptions o;
    o.source.kind = metrack::io::SourceKind::kSimulated;
    o.source.fast = true;
    o.source.simulation.scenario = scenario;
    o.source.simulation.duration_s = s;
    o.source.simulation.rig_phases = true;
    o.source.simulation.imperfections = "noise-only";
    o.duration_s = s;
    o.raw = false;
    o.metadata.subject = "P01";
    o.metadata.task = task;
    o.out_path = (work + "/knee-" + QString::fromStdString(scenario) + ".h5").toStdString();
    return metrack::io::run_record(o).closed_cleanly ? o.out_path : std::string();
  };
  const std::string still = record("stand", "static", 5.0);
  const std::string walk = record("gait", "treadmill walk 1 m/s", 60.0);
  if (still.empty() || walk.empty()) return false;
  metrack::ui::ShellWindow shell;
  shell.resize(1366, 768);
  shell.show();
  shell.switchTo(metrack::ui::ShellWindow::kReview);
  metrack::ui::ReviewWorkspace* ws = shell.review();
  if (!ws->openSession(QString::fromStdString(walk))) return false;
  ws->setRange(20.0, 40.0);
  ws->setStaticTrial(QString::fromStdString(still));
  if (!ws->computeKneeAngles()) return false;
  QTest::qWait(500);
  bool ok = save(shell, out + "/review-knee-angles.png");
  const metrack::io::ClinicianReport r = metrack::io::build_clinician_report(
      {.session_path = walk, .from_s = 20.0, .to_s = 40.0, .static_path = still});
  QImage page(1240, 1754, QImage::Format_RGB32);
  page.fill(Qt::white);
  QPainter painter(&page);
  metrack::ui::paint_report_page(painter, QRectF(0, 0, page.width(), page.height()), r, 0);
  painter.end();
  ok &= page.save(out + "/report-knee-page-1.png");
  qInfo("%s %s/report-knee-page-1.png", ok ? "wrote" : "FAILED", qPrintable(out));
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  QTemporaryDir config;
  qputenv("XDG_CONFIG_HOME", config.path().toUtf8());  // no saved layout
  QApplication app(argc, argv);
  QApplication::setOrganizationName("metrack-screenshots");
  const QString out = argc > 1 ? argv[1] : "resources/screenshots";
  QDir().mkpath(out);
  // "calibrate" / "review": only those workspaces.
  if (argc > 2 && QString(argv[2]) == "calibrate")
    return calibrate_shots(out, config.path()) ? 0 : 1;
  if (argc > 2 && QString(argv[2]) == "review") return review_shots(out, config.path()) ? 0 : 1;
  if (argc > 2 && QString(argv[2]) == "wiring") return wiring_shots(out, config.path()) ? 0 : 1;
  if (argc > 2 && QString(argv[2]) == "compare") return compare_shots(out, config.path()) ? 0 : 1;
  if (argc > 2 && QString(argv[2]) == "pose") return pose_shots(out) ? 0 : 1;
  if (argc > 2 && QString(argv[2]) == "lsl") return lsl_shots(out) ? 0 : 1;  // not in the default run: sockets
  if (argc > 2 && QString(argv[2]) == "knee") return knee_shots(out, config.path()) ? 0 : 1;
  metrack::ui::LiveWorkspace w;
  w.resize(1366, 768);
  w.show();
  if (!w.start()) return 1;
  w.resize(1366, 768);  // again: shown, the window took the size it had before
  QTest::qWait(12000);  // past phase learning (10 s) and the coils' nominal (2 s)
  bool ok = true;
  show_only(w, "distanceDock");
  ok &= save(w, out + "/distances.png");
  show_only(w, "spectrumDock");
  ok &= save(w, out + "/spectra.png");
  if (auto* band = w.spectrumView()->findChild<QComboBox*>("spectrumBand")) {
    band->setCurrentIndex(1);  // the carrier band, labelled
    QTest::qWait(800);
    ok &= save(w, out + "/spectra-carriers.png");
    band->setCurrentIndex(0);
  }
  show_only(w, "coilDock");
  ok &= save(w, out + "/coil-currents.png");
  show_only(w, "healthDock");
  QTest::qWait(1200);  // one more health update (1 Hz)
  ok &= save(w, out + "/channel-health.png");
  show_only(w, "rigDock");
  ok &= save(w, out + "/rig.png");
  // Everything at once (what the CPU figure is measured with).
  w.tileViews();
  QTest::qWait(1500);

  ok &= save(w, out + "/all-views.png");
  // An alarm: coil A1.y silenced in the simulator.
  show_only(w, "coilDock");
  if (auto* sim = dynamic_cast<metrack::io::SimDevice*>(w.device()))
    sim->set_coil_current_scale(4, 0.0);
  QTest::qWait(1500);
  ok &= save(w, out + "/coil-alarm.png");
  if (auto* sim = dynamic_cast<metrack::io::SimDevice*>(w.device()))
    sim->set_coil_current_scale(4, 1.0);
  // The record dialog, filled in.
  metrack::ui::RecordDialog dialog(QDir::homePath(), &w);
  dialog.setSubject("P07");
  dialog.show();
  QTest::qWait(300);
  ok &= save(dialog, out + "/record-dialog.png");
  dialog.hide();
  w.stop();
  w.hide();
  ok &= characterize_shots(out, config.path());
  ok &= calibrate_shots(out, config.path());
  ok &= review_shots(out, config.path());
  ok &= wiring_shots(out, config.path());
  ok &= compare_shots(out, config.path());
  return ok ? 0 : 1;
}
