// Writes the README's screenshots of metrack-studio (not a test): runs the
// simulated rig for a while, then grabs each main view at 1600 x 1000.
//   DISPLAY=:99 studio_screenshots OUT_DIR   (or QT_QPA_PLATFORM=offscreen)
#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QPixmap>
#include <QTemporaryDir>
#include <QTest>

#include "io/device/sim_device.h"
#include "ui/main_window.h"
#include "ui/record_dialog.h"

namespace {

void show_only(metrack::ui::MainWindow& w, const QString& name) {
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

}  // namespace

int main(int argc, char** argv) {
  QTemporaryDir config;
  qputenv("XDG_CONFIG_HOME", config.path().toUtf8());  // no saved layout
  QApplication app(argc, argv);
  QApplication::setOrganizationName("metrack-screenshots");
  const QString out = argc > 1 ? argv[1] : "resources/screenshots";
  QDir().mkpath(out);
  metrack::ui::MainWindow w;
  w.resize(1600, 1000);
  w.show();
  if (!w.start()) return 1;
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
  if (auto* sim = dynamic_cast<metrack::io::SimDevice*>(w.device())) sim->set_coil_current_scale(4, 0.0);
  QTest::qWait(1500);
  ok &= save(w, out + "/coil-alarm.png");
  if (auto* sim = dynamic_cast<metrack::io::SimDevice*>(w.device())) sim->set_coil_current_scale(4, 1.0);
  // The record dialog, filled in.
  metrack::ui::RecordDialog dialog(QDir::homePath(), &w);
  dialog.setSubject("P07");
  dialog.show();
  QTest::qWait(300);
  ok &= save(dialog, out + "/record-dialog.png");
  dialog.hide();
  w.stop();
  return ok ? 0 : 1;
}
