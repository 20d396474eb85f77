// The Characterize workspace and the shell, offscreen (issue 10). QTest drives
// the workbench on the simulated bench as an operator would: the live |H1|
// converges (eps < 5 %), the fit matches the simulator's truth within the
// paper method's limits (0.3 Hz, 3 %, 3 deg), the element written into a rig
// equals the fit, and the characterization session holds the fit. The shell
// lets one workspace acquire at a time and asks before leaving a recording.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

#include <gtest/gtest.h>
#include <QApplication>
#include <QComboBox>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QMenuBar>
#include <QTest>

#include "core/units.h"
#include "io/jobs/simulate.h"
#include "io/rig_json.h"
#include "io/session_h5/characterization_session.h"
#include "tests/support/qt_wait.h"
#include "tests/support/temp_dir.h"
#include "ui/characterize/bench_setup_panel.h"
#include "ui/characterize/characterize_workspace.h"
#include "ui/live/live_workspace.h"
#include "ui/shell/shell_window.h"

namespace {

using metrack::ui::CharacterizeWorkspace;

using metrack::test::wait_until;

std::string simulated_rig(const metrack::test::TempDir& dir) {
  metrack::io::SimulateOptions sim;
  sim.duration_s = 0.5;
  sim.out_dir = dir.file("rig");
  metrack::io::run_simulate(sim);
  return dir.file("rig/rig.json");
}

// Averages `element` on the fast simulated bench until ready and 30 s, then fits.
void measure(CharacterizeWorkspace& ws, const QString& element) {
  ws.setupPanel()->setSimulated(element, 3, true);
  ws.setupPanel()->setElement(element);
  ASSERT_TRUE(ws.start()) << ws.lastMessage().toStdString();
  ASSERT_TRUE(wait_until(
      [&] {
        const auto& s = ws.lastStatus();
        return s && s->progress && s->progress->ready && s->seconds >= 30.0;
      },
      60000));
  ASSERT_TRUE(ws.stopAndFit());
  ASSERT_TRUE(wait_until([&] { return !ws.fitting(); }, 30000));
}

TEST(CharacterizeWorkspace, TwoTableA1ElementsFitAsTheTruthSaysAndGoIntoTheRig) {
  metrack::test::TempDir dir;
  const std::string rig_path = simulated_rig(dir);
  CharacterizeWorkspace ws;
  ws.show();
  ws.setRecordFolder(QString::fromStdString(dir.file("sessions")));
  ASSERT_TRUE(ws.openRig(QString::fromStdString(rig_path)));
  ws.queueElements({"S1-Y", "S3-Z"});
  EXPECT_EQ(ws.setupPanel()->element(), "S1-Y");  // the queue's first goes into the coil
  for (const QString element : {"S1-Y", "S3-Z"}) {
    measure(ws, element);
    ASSERT_TRUE(ws.lastFit().has_value()) << ws.lastMessage().toStdString();
    const auto& fit = ws.lastFit()->result.fit;
    const metrack::sim::CharacterizationTruth& truth = *ws.bench().truth();
    EXPECT_NEAR(fit.response.center_frequency_hz, truth.peak_frequency_hz, 0.3);
    EXPECT_NEAR(fit.sensitivity_v_per_t / truth.peak_sensitivity_v_per_t, 1.0, 0.03);
    for (std::size_t k = 0; k < fit.carrier_phase_rad.size(); ++k) {
      const double t = truth.residual_phase_rad(fit.response, fit.carrier_hz[k]);
      EXPECT_LT(std::abs(metrack::rad_to_deg(
                    std::remainder(fit.carrier_phase_rad[k] - t, metrack::kTwoPi))),
                3.0);
    }
    EXPECT_TRUE(ws.lastFit()->quality.passed());
    // Each of the fit's warnings (as the CLI prints them) is in the log.
    for (const std::string& w : fit.warnings)
      EXPECT_TRUE(ws.logText().contains(QString::fromStdString(w))) << w;
  }
  ASSERT_EQ(ws.queue().size(), 2u);
  EXPECT_EQ(ws.queueTable()->rowCount(), 2);
  EXPECT_EQ(ws.queueTable()->item(0, 1)->text(), "fitted");

  // "Save as a new rig" onto the rig itself is refused in the studio's words
  // (not the CLI's --rig-out), and the rig stays as it was.
  const std::string rig_text_before = [&] {
    std::ifstream in(rig_path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  EXPECT_FALSE(ws.writeIntoRig(QString::fromStdString(rig_path)));
  EXPECT_TRUE(ws.lastMessage().contains("the new rig")) << ws.lastMessage().toStdString();
  EXPECT_FALSE(ws.lastMessage().contains("--rig-out")) << ws.lastMessage().toStdString();
  {
    std::ifstream in(rig_path);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), rig_text_before);
  }

  // Into a new rig file: each element equals its fit (as rounded for the file).
  const std::string out = dir.file("characterized.json");
  ASSERT_TRUE(ws.writeIntoRig(QString::fromStdString(out))) << ws.lastMessage().toStdString();
  const metrack::Rig written = metrack::io::read_rig_file(out);
  const metrack::Rig before = metrack::io::read_rig_file(rig_path);
  for (std::size_t q = 0; q < 2; ++q) {
    const auto& item = ws.queue()[q];
    const auto& fit = item.report->result.fit;
    const auto [s, i] = metrack::io::find_element(written, item.element.toStdString(), out);
    const metrack::Element& e = written.sensors[s].elements[i];
    EXPECT_NEAR(e.center_frequency_hz, fit.response.center_frequency_hz, 1e-3);
    EXPECT_NEAR(e.bandwidth_hz, fit.response.bandwidth_hz, 1e-3);
    EXPECT_NEAR(e.gain_db, fit.response.gain_db, 1e-3);
    EXPECT_NEAR(e.sensitivity_v_per_t, fit.sensitivity_v_per_t, 0.5);
    ASSERT_TRUE(e.carrier_phase_rad.has_value());
    for (std::size_t k = 0; k < 6; ++k)
      EXPECT_NEAR((*e.carrier_phase_rad)[k], fit.carrier_phase_rad[k], 1e-3);
    // The session it came from holds the same fit.
    const metrack::io::CharacterizationSessionReader session(item.session_path.toStdString());
    const auto data = session.read_all();
    EXPECT_TRUE(data.has_results);
    EXPECT_EQ(data.setup.element, item.element.toStdString());
    EXPECT_EQ(data.transfer.segments, item.report->result.transfer.segments);
    EXPECT_NE(data.fit_json.find("center_frequency_hz"), std::string::npos);
    // ... and h5py reads it with the documented layout.
    const std::string python = METRACK_H5PY_PYTHON;
    ASSERT_FALSE(python.empty()) << "no python3 with h5py (install python3-h5py)";
    const std::string out = dir.file("h5py.txt");
    const std::string cmd =
        python +
        " -c \"import sys, json, h5py; f = h5py.File(sys.argv[1], 'r'); "
        "fit = json.loads(bytes(f['results/fit_json'][()]).decode()); "
        "print(f.attrs['format'], f.attrs['element'], f.attrs['end_reason'].decode(), "
        "f['raw/samples'].shape[0], f['raw/samples'].shape[1], f.attrs['frames'], "
        "'%.6f' % fit['center_frequency_hz'])\" '" +
        item.session_path.toStdString() + "' > '" + out + "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << std::ifstream(out).rdbuf();
    std::stringstream text;
    text << std::ifstream(out).rdbuf();
    char fc[32];
    std::snprintf(fc, sizeof fc, "%.6f", fit.response.center_frequency_hz);
    EXPECT_EQ(text.str(), "metrack-characterization-session/1 " + item.element.toStdString() +
                              " fitted " + std::to_string(session.frames()) + " 2 " +
                              std::to_string(session.frames()) + " " + fc + "\n");
  }
  // Compared with its own session, an element has moved by nothing.
  ASSERT_TRUE(ws.compareWithSession(ws.queue()[0].session_path)) << ws.lastMessage().toStdString();
  EXPECT_EQ(ws.queueTable()->item(0, 6)->text(), "+0.00");
  EXPECT_EQ(ws.queueTable()->item(0, 7)->text(), "+0.0");
  EXPECT_FALSE(ws.compareWithSession(QString::fromStdString(rig_path)));  // not a session
  // The other elements and the input rig are as they were.
  EXPECT_EQ(written.sensors[0].elements[0].center_frequency_hz,
            before.sensors[0].elements[0].center_frequency_hz);
  EXPECT_EQ(metrack::io::read_rig_file(rig_path).sensors[1].elements[1].center_frequency_hz,
            before.sensors[1].elements[1].center_frequency_hz);
}

// One element choice: the simulated coil's element and the element being
// characterized follow each other, and where they still differ (a name that is
// not in Table A1) the sweep is refused instead of saved under the wrong name.
TEST(CharacterizeWorkspace, TheCoilsElementAndTheElementAreOneChoice) {
  CharacterizeWorkspace ws;
  ws.show();
  auto* sim = ws.findChild<QComboBox*>("simElement");
  auto* element = ws.findChild<QComboBox*>("benchElement");
  ASSERT_NE(sim, nullptr);
  ASSERT_NE(element, nullptr);
  sim->setCurrentText("S1-Y");
  EXPECT_EQ(ws.setupPanel()->element(), "S1-Y");
  element->setCurrentText("S0-X");
  EXPECT_EQ(ws.setupPanel()->simulatedElement(), "S0-X");
  element->setCurrentText("my new sensor");
  EXPECT_EQ(ws.setupPanel()->simulatedElement(), "S0-X");
  EXPECT_FALSE(ws.start());
  EXPECT_TRUE(ws.lastMessage().contains("holds S0-X but the element is my new sensor"))
      << ws.lastMessage().toStdString();
  // "new" in the coil: a new sensor, named as the user likes.
  sim->setCurrentText("new");
  EXPECT_EQ(ws.setupPanel()->element(), "my new sensor");
}

TEST(CharacterizeWorkspace, ProblemsAreMessagesNeverFits) {
  metrack::test::TempDir dir;
  CharacterizeWorkspace ws;
  ws.show();
  ws.setRecordSessions(false);
  // A replay of a file that is not there.
  ws.setupPanel()->setReplay(QString::fromStdString(dir.file("missing.wav")), true);
  EXPECT_FALSE(ws.start());
  EXPECT_TRUE(ws.lastMessage().contains("missing.wav")) << ws.lastMessage().toStdString();
  // Stop & fit before a single segment was averaged.
  ws.setupPanel()->setSimulated("S0-X", 1, false);
  ASSERT_TRUE(ws.start());
  ASSERT_TRUE(ws.stopAndFit());
  ASSERT_TRUE(wait_until([&] { return !ws.fitting(); }, 10000));
  EXPECT_FALSE(ws.lastFit().has_value());
  EXPECT_EQ(ws.queue().back().state, CharacterizeWorkspace::QueueItem::State::kFailed);
  EXPECT_FALSE(ws.queue().back().message.isEmpty());
  // A clipping input stops the noise.
  ws.setupPanel()->setSimulated("S0-X", 1, true);
  ws.setupPanel()->setNoiseLevel(1.0);
  ASSERT_TRUE(ws.start());
  ASSERT_TRUE(wait_until([&] { return !ws.bench().running(); }, 10000));
  EXPECT_TRUE(ws.lastMessage().contains("clipped")) << ws.lastMessage().toStdString();
  // Nothing fitted: nothing to write.
  EXPECT_FALSE(ws.writeIntoRig(QString::fromStdString(dir.file("x.json"))));
}

TEST(Shell, OneWorkspaceAcquiresAtATimeAndLeavingARecordingAsks) {
  metrack::test::TempDir dir;
  metrack::ui::ShellWindow shell;
  shell.show();
  ASSERT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kLive));
  metrack::ui::LiveWorkspace& live = *shell.live();
  ASSERT_TRUE(live.startRecording(QString::fromStdString(dir.file("s.h5")), {}));
  QTest::qWait(300);
  int asked = 0;
  shell.setSwitchConfirmation([&](const QString& text) {
    EXPECT_TRUE(text.contains("recording"));
    return ++asked > 1;  // "no", then "yes"
  });
  EXPECT_FALSE(shell.switchTo(metrack::ui::ShellWindow::kCharacterize));
  EXPECT_EQ(shell.currentIndex(), metrack::ui::ShellWindow::kLive);
  EXPECT_TRUE(live.recording());
  EXPECT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kCharacterize));
  EXPECT_EQ(asked, 2);
  EXPECT_FALSE(live.running());  // stopped, its session closed
  // The menus follow the workspace.
  QStringList menus;
  for (QAction* a : shell.menuBar()->actions()) menus << a->text();
  EXPECT_TRUE(menus.contains("&Bench")) << menus.join(",").toStdString();
  EXPECT_FALSE(menus.contains("&Acquisition"));
  // Characterize acquires; going back to Live stops it (no recording: no question).
  shell.characterize()->setRecordSessions(false);
  shell.characterize()->setupPanel()->setSimulated("S0-X", 1, false);
  ASSERT_TRUE(shell.characterize()->start());
  EXPECT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kLive));
  EXPECT_EQ(asked, 2);
  EXPECT_FALSE(shell.characterize()->acquiring());
}

TEST(Shell, EachWorkspaceKeepsItsOwnLayout) {
  {
    metrack::ui::ShellWindow shell;
    shell.show();
    shell.characterize()->dock("fitDock")->hide();
    ASSERT_TRUE(shell.live()->dock("logDock")->isVisible());
    shell.close();
  }
  metrack::ui::ShellWindow again;
  again.show();
  EXPECT_FALSE(again.characterize()->dock("fitDock")->isVisible());
  EXPECT_TRUE(again.live()->dock("logDock")->isVisible());
  again.characterize()->dock("fitDock")->show();
  again.close();
}

}  // namespace
