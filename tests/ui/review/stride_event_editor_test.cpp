// Review's stride event editor (ui/review/stride_event_editor.h), offscreen: events moved by
// dragging a line, deleted by a right-click and added by a double-click on the plots, undone
// until saved, saved beside the session; the Gait tab goes stale and then reports the edits;
// and the gait CSV of the edited session is byte for byte the one `metrack export --gait-csv`
// writes after the same edits made with `metrack gait-events`.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <QPlainTextEdit>
#include <QTabWidget>
#include <QTest>

#include "io/review/stride_edits.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/cli_runner.h"
#include "tests/support/files.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"
#include "ui/plots/plot_widget.h"
#include "ui/review/review_workspace.h"
#include "ui/review/stride_event_editor.h"

namespace {

using metrack::gait::Leg;
using metrack::ui::ReviewWorkspace;
using metrack::ui::StrideEventEditor;

std::string g17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

QPoint at_time(metrack::ui::PlotWidget* plot, double t_s) {
  return {static_cast<int>(std::lround(plot->pixelAtX(t_s))), plot->canvas()->height() / 2};
}

TEST(StrideEventEditor, MouseEditsGiveTheSameGaitAsTheCliEdits) {
  const metrack::test::TempDir dir;
  const std::string gui_session = dir.file("gui.h5"), cli_session = dir.file("cli.h5");
  ASSERT_TRUE(metrack::test::record_sim_session({.path = gui_session, .seconds = 30.0}).closed_cleanly);
  std::filesystem::copy_file(gui_session, cli_session);
  const std::string recorded = metrack::test::file_bytes(gui_session);

  ReviewWorkspace ws;
  ws.resize(1366, 768);
  ws.show();
  ASSERT_TRUE(ws.openSession(QString::fromStdString(gui_session))) << ws.lastMessage().toStdString();
  ws.setRange(5.0, 25.0);
  StrideEventEditor* ed = ws.strideEditor();
  ASSERT_NE(ed, nullptr);
  ws.findChild<QTabWidget*>()->setCurrentWidget(ed);
  EXPECT_FALSE(ed->hasEvents());
  EXPECT_FALSE(ed->deleteEvent(Leg::kLeft, 10.0));  // nothing found yet: refused, said
  ASSERT_TRUE(ws.computeGait()) << ws.lastMessage().toStdString();
  ASSERT_TRUE(ed->hasEvents());
  QApplication::processEvents();
  const std::vector<double> left = ed->events(Leg::kLeft), right = ed->events(Leg::kRight);
  ASSERT_GE(left.size(), 15u);
  ASSERT_GE(right.size(), 15u);

  // Drag the 6th left event 12 px to the right.
  auto* lp = ed->plot(Leg::kLeft);
  const QPoint from = at_time(lp, left[5]), to = from + QPoint(12, 0);
  QTest::mousePress(lp->canvas(), Qt::LeftButton, {}, from);
  QTest::mouseMove(lp->canvas(), from + QPoint(6, 0));
  QTest::mouseMove(lp->canvas(), to);
  QTest::mouseRelease(lp->canvas(), Qt::LeftButton, {}, to);
  ASSERT_EQ(ed->unsavedCount(), 1u) << ed->lastMessage().toStdString();
  const double moved_to = lp->xAtPixel(to.x());
  EXPECT_NEAR(ed->events(Leg::kLeft)[5], moved_to, 1e-9);
  EXPECT_GT(moved_to - left[5], 0.1);
  EXPECT_TRUE(ws.gaitResultsStale());
  EXPECT_TRUE(ws.gaitText()->toPlainText().startsWith("⚠")) << ws.gaitText()->toPlainText().toStdString();

  // Right-click the 9th right event: deleted.
  auto* rp = ed->plot(Leg::kRight);
  QTest::mouseClick(rp->canvas(), Qt::RightButton, {}, at_time(rp, right[8]));
  ASSERT_EQ(ed->unsavedCount(), 2u) << ed->lastMessage().toStdString();
  EXPECT_EQ(ed->events(Leg::kRight).size() + 1, right.size());

  // Double-click halfway between the 12th and 13th right events: one added there.
  const double mid = 0.5 * (right[11] + right[12]);
  QTest::mouseDClick(rp->canvas(), Qt::LeftButton, {}, at_time(rp, mid));
  ASSERT_EQ(ed->unsavedCount(), 3u) << ed->lastMessage().toStdString();
  EXPECT_EQ(ed->events(Leg::kRight).size(), right.size());

  // One more, undone: the events are as before it.
  ASSERT_TRUE(ed->deleteEvent(Leg::kLeft, left[10] + 0.02));
  EXPECT_EQ(ed->events(Leg::kLeft).size() + 1, left.size());
  ASSERT_TRUE(ed->undo());
  EXPECT_EQ(ed->events(Leg::kLeft).size(), left.size());
  EXPECT_EQ(ed->unsavedCount(), 3u);
  // A bad edit is refused with its reason: no event there, or outside the session.
  EXPECT_FALSE(ed->deleteEvent(Leg::kLeft, 0.5 * (left[2] + left[3])));
  EXPECT_NE(ed->lastMessage().indexOf("no left stride event within"), -1)
      << ed->lastMessage().toStdString();
  EXPECT_FALSE(ed->addEvent(Leg::kLeft, 1e6));
  EXPECT_NE(ed->lastMessage().indexOf("outside the session"), -1);
  EXPECT_FALSE(ed->addEvent(Leg::kLeft, std::nan("")));

  ASSERT_TRUE(ed->save()) << ed->lastMessage().toStdString();
  EXPECT_EQ(ed->unsavedCount(), 0u);
  EXPECT_FALSE(ed->undo());  // saved: `metrack gait-events undo` takes it back, not this
  const auto stored = metrack::io::read_stride_edits(
      gui_session, metrack::io::SessionReader(gui_session).created_utc());
  ASSERT_EQ(stored.size(), 3u);
  EXPECT_EQ(metrack::test::file_bytes(gui_session), recorded);  // the recording untouched

  ASSERT_TRUE(ws.computeGait());
  EXPECT_FALSE(ws.gaitResultsStale());
  const std::string text = ws.gaitText()->toPlainText().toStdString();
  EXPECT_NE(text.find("stride events edited by hand: 3 (left: 1 moved; right: 1 added, 1 deleted)"),
            std::string::npos)
      << text;
  const QString gui_csv = QString::fromStdString(dir.file("gui_gait.csv"));
  ASSERT_TRUE(ws.exportGaitCsv(gui_csv)) << ws.lastMessage().toStdString();

  // The same edits with the CLI on the copy.
  const std::string cli = "gait-events --session '" + cli_session + "' ";
  for (const auto& e : stored) {
    std::string args = std::string(metrack::gait::to_string(e.edit.kind)) + " --leg " +
                       metrack::gait::to_string(e.leg) + " --at " + g17(e.edit.time_s);
    if (e.edit.kind == metrack::gait::StrideEditKind::kMove) args += " --to " + g17(e.edit.to_s);
    const auto r = metrack::test::run(cli + args);
    ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.output;
  }
  const auto list = metrack::test::run(cli + "list");
  EXPECT_NE(list.output.find("3 stride event edits"), std::string::npos) << list.output;
  const auto r = metrack::test::run("export --session '" + cli_session + "' --gait-csv '" +
                                    dir.file("cli_gait.csv") + "' --from 5 --to 25");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string bytes = metrack::test::file_bytes(gui_csv.toStdString());
  EXPECT_EQ(bytes, metrack::test::file_bytes(dir.file("cli_gait.csv")));
  EXPECT_NE(bytes.find("stride events edited by hand,,1,2,"), std::string::npos) << bytes;
}

}  // namespace
