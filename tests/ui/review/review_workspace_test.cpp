// The Review workspace, offscreen (issue 12): a recorded simulated gait
// session opened, a range selected, and what the workspace shows checked
// against an independent computation from SessionReader::read_all(): the
// statistics (core/calibration/metrics.h rules), the grid's and the
// overview's curves, the CSV export of the range. Then bad files: refused
// by name, the open session kept. And the shell's fourth mode.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <QAction>
#include <QApplication>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileInfo>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSettings>
#include <QTableWidget>
#include <QTimer>
#include <QToolBar>
#include <QUrl>
#include <nlohmann/json.hpp>

#include "core/calibration/metrics.h"
#include "io/jobs/evaluate.h"
#include "io/jobs/process.h"
#include "io/jobs/record.h"
#include "io/jobs/simulate.h"
#include "io/review/annotations.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/cli_runner.h"
#include "tests/support/files.h"
#include "tests/support/qt_wait.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"
#include "ui/live/live_workspace.h"
#include "ui/plots/plot_widget.h"
#include "ui/review/bids_export_dialog.h"
#include "ui/review/review_workspace.h"
#include "ui/shell/shell_window.h"

namespace {

using metrack::ui::ReviewWorkspace;

std::string record_gait(const metrack::test::TempDir& dir, double seconds) {
  const std::string path = dir.file("walk.h5");
  const auto r = metrack::test::record_sim_session(
      {.path = path, .seconds = seconds, .subject = "P01", .task = "walk"});
  EXPECT_TRUE(r.closed_cleanly) << r.end_reason;
  return path;
}

// Runs `act` on the first modal dialog of type W once it is open (polled
// from the event loop that the dialog's exec() runs).
template <class W>
void when_modal(std::function<void(W*)> act) {
  auto* poll = new QTimer;
  poll->setInterval(20);
  QObject::connect(poll, &QTimer::timeout, [poll, act] {
    if (auto* w = qobject_cast<W*>(QApplication::activeModalWidget())) {
      poll->stop();
      poll->deleteLater();
      act(w);
    }
  });
  poll->start();
}

bool same(double a, double b) {
  return a == b || (std::isnan(a) && std::isnan(b));
}

TEST(ReviewWorkspace, StatisticsGridOverviewAndCsvOfARange) {
  const metrack::test::TempDir dir;
  const std::string path = record_gait(dir, 30.0);
  ReviewWorkspace ws;
  ws.show();
  EXPECT_FALSE(ws.acquiring());
  EXPECT_FALSE(ws.recordingData());
  ASSERT_TRUE(ws.openSession(QString::fromStdString(path))) << ws.lastMessage().toStdString();
  EXPECT_EQ(ws.metadataLabel("Subject")->text(), "P01");
  {
    // The session's quality, against a count of its own from read_all().
    const metrack::io::SessionData s = metrack::io::SessionReader(path).read_all();
    std::int64_t valid = 0, cells = 0;
    for (const auto& pair : s.reason)
      for (const std::uint8_t code : pair) {
        valid += code == 0;
        ++cells;
      }
    EXPECT_EQ(ws.metadataLabel("Quality")->text(),
              QString("%1 % valid · 0 dropped frames · 0 coil alarms")
                  .arg(100.0 * static_cast<double>(valid) / static_cast<double>(cells), 0, 'f', 1));
  }
  EXPECT_EQ(ws.metadataLabel("Task")->text(), "walk");
  EXPECT_TRUE(
      ws.recentFiles().contains(QFileInfo(QString::fromStdString(path)).absoluteFilePath()));
  // The default range: the first 10 s.
  EXPECT_DOUBLE_EQ(ws.rangeFrom(), 0.0);
  EXPECT_DOUBLE_EQ(ws.rangeTo(), 10.0);

  ws.setRange(5.0, 15.0);
  EXPECT_DOUBLE_EQ(ws.rangeFrom(), 5.0);
  EXPECT_DOUBLE_EQ(ws.rangeTo(), 15.0);

  // Independently: every frame of the session, those with 5 <= t <= 15.
  const metrack::io::SessionData all = metrack::io::SessionReader(path).read_all();
  const std::size_t pairs = all.distance_m.size();
  ASSERT_EQ(pairs, 8u);
  std::vector<std::size_t> in_range;
  for (std::size_t f = 0; f < all.time_s.size(); ++f)
    if (all.time_s[f] >= 5.0 && all.time_s[f] <= 15.0) in_range.push_back(f);
  ASSERT_GT(in_range.size(), 900u);  // ~10 s x 93.75 frames/s
  EXPECT_EQ(ws.rangeFrames(), static_cast<std::int64_t>(in_range.size()));

  const auto stats = ws.rangeStatistics();
  const auto max_abs = ws.rangeMaxAbsError();
  const auto valid = ws.rangeValidFrames();
  ASSERT_EQ(stats.size(), pairs);
  ASSERT_EQ(max_abs.size(), pairs);
  QTableWidget* table = ws.statisticsTable();
  ASSERT_EQ(table->rowCount(), static_cast<int>(pairs));
  int mae_column = -1, frames_column = -1;
  for (int c = 0; c < table->columnCount(); ++c) {
    if (table->horizontalHeaderItem(c)->text() == "MAE cm") mae_column = c;
    if (table->horizontalHeaderItem(c)->text() == "Frames") frames_column = c;
  }
  ASSERT_GE(mae_column, 0);
  ASSERT_GE(frames_column, 0);
  for (std::size_t p = 0; p < pairs; ++p) {
    std::vector<double> est, truth;
    std::int64_t n_valid = 0;
    double m = 0.0;
    for (std::size_t f : in_range) {
      est.push_back(all.distance_m[p][f]);
      truth.push_back(all.reference_distance_m[p][f]);
      if (all.reason[p][f] == 0) ++n_valid;
      const double e = all.distance_m[p][f], t = all.reference_distance_m[p][f];
      if (std::isfinite(e) && std::isfinite(t) && t <= 0.6) m = std::max(m, std::abs(e - t));
    }
    const auto expected = metrack::calibration::pair_error_stats(est, truth, 0.6);
    EXPECT_GT(expected.count, 0u) << p;
    EXPECT_EQ(stats[p].count, expected.count) << p;
    EXPECT_TRUE(same(stats[p].mae_m, expected.mae_m)) << p;
    EXPECT_TRUE(same(stats[p].rmse_m, expected.rmse_m)) << p;
    EXPECT_TRUE(same(stats[p].mean_error_m, expected.mean_error_m)) << p;
    EXPECT_EQ(max_abs[p], m) << p;
    EXPECT_EQ(valid[p], n_valid) << p;
    EXPECT_EQ(table->item(static_cast<int>(p), frames_column)->text().toLongLong(),
              static_cast<long long>(in_range.size()));
    EXPECT_EQ(table->item(static_cast<int>(p), mae_column)->text(),
              QString::number(expected.mae_m * 100.0, 'f', 2));

    // The grid: distance and reference over the range.
    metrack::ui::PlotWidget* plot = ws.pairPlot(static_cast<int>(p));
    ASSERT_NE(plot, nullptr);
    EXPECT_EQ(plot->pointCount(ws.distanceCurve()), static_cast<int>(in_range.size()));
    EXPECT_EQ(plot->pointCount(ws.referenceCurve()), static_cast<int>(in_range.size()));
    EXPECT_DOUBLE_EQ(plot->xRange().first, 5.0);
    EXPECT_DOUBLE_EQ(plot->xRange().second, 15.0);
    // In cm, as Live and the statistics (the session keeps metres); the
    // estimate drawn above the reference; the first plot's legend names both.
    EXPECT_EQ(plot->yLabel(), "cm");
    const std::vector<double> shown = plot->curveValues(ws.distanceCurve());
    const std::vector<double> shown_ref = plot->curveValues(ws.referenceCurve());
    ASSERT_EQ(shown.size(), in_range.size());
    ASSERT_EQ(shown_ref.size(), in_range.size());
    for (std::size_t i = 0; i < in_range.size(); ++i) {
      EXPECT_TRUE(same(shown[i], 100.0 * est[i])) << p << " frame " << i;
      EXPECT_TRUE(same(shown_ref[i], 100.0 * truth[i])) << p << " frame " << i;
    }
    EXPECT_TRUE(plot->drawnAbove(ws.distanceCurve(), ws.referenceCurve())) << p;
    if (p == 0) {
      const auto names = plot->legendNames();
      EXPECT_EQ(std::count(names.begin(), names.end(), QString("estimate")), 1);
      EXPECT_EQ(std::count(names.begin(), names.end(), QString("reference")), 1);
    }
  }
  // The error columns come before the n/a-by-reason ones (on screen at the
  // default size, not after a dozen counts).
  for (int c = 0; c < mae_column; ++c)
    EXPECT_FALSE(table->horizontalHeaderItem(c)->text().startsWith("n/a"))
        << table->horizontalHeaderItem(c)->text().toStdString();
  // The overview: the envelope of the whole session, in cm too.
  EXPECT_GT(ws.overviewColumns(), 100);
  EXPECT_EQ(ws.overviewPlot()->pointCount(ws.overviewMinCurve()), ws.overviewColumns());
  EXPECT_EQ(ws.overviewPlot()->yLabel(), "cm");
  {
    double lowest_m = std::numeric_limits<double>::infinity();
    for (const double d : all.distance_m[0])
      if (std::isfinite(d)) lowest_m = std::min(lowest_m, d);
    double lowest_shown = std::numeric_limits<double>::infinity();
    for (const double v : ws.overviewPlot()->curveValues(ws.overviewMinCurve()))
      if (std::isfinite(v)) lowest_shown = std::min(lowest_shown, v);
    EXPECT_NEAR(lowest_shown, 100.0 * lowest_m, 1e-9);
  }

  // CSV of the range: one data row per frame in range, same times.
  const std::string csv = dir.file("range.csv");
  ASSERT_TRUE(ws.exportCsv(QString::fromStdString(csv))) << ws.lastMessage().toStdString();
  {
    std::ifstream in(csv);
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(line.rfind("time_s,", 0), 0u) << line;
    std::size_t rows = 0;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      ASSERT_LT(rows, in_range.size());
      const double t = std::strtod(line.substr(0, line.find(',')).c_str(), nullptr);
      EXPECT_EQ(t, all.time_s[in_range[rows]]) << rows;
      ++rows;
    }
    EXPECT_EQ(rows, in_range.size());
  }
  // An existing file is refused unless forced.
  EXPECT_FALSE(ws.exportCsv(QString::fromStdString(csv)));
  EXPECT_TRUE(ws.lastMessage().contains("CSV export")) << ws.lastMessage().toStdString();
  EXPECT_TRUE(ws.exportCsv(QString::fromStdString(csv), true)) << ws.lastMessage().toStdString();

  // The gait parameters of a range with strides (the whole session).
  ws.setRange(0.0, 30.0);
  EXPECT_TRUE(ws.computeGait()) << ws.gaitText()->toPlainText().toStdString();
  EXPECT_FALSE(ws.gaitText()->toPlainText().isEmpty());
  EXPECT_TRUE(ws.gaitText()->toPlainText().contains("cadence", Qt::CaseInsensitive))
      << ws.gaitText()->toPlainText().toStdString();
  // The results say the range they are of; once the range moves on they say so
  // (and are no longer those of the range shown) until Gait runs again.
  EXPECT_TRUE(ws.gaitText()->toPlainText().startsWith("Gait parameters of 0.00 – 30.00 s"))
      << ws.gaitText()->toPlainText().toStdString();
  EXPECT_FALSE(ws.gaitResultsStale());
  ws.setRange(15.36, 25.36);
  EXPECT_TRUE(ws.gaitResultsStale());
  EXPECT_TRUE(ws.gaitText()->toPlainText().contains("not of the range now (15.36 – 25.36 s)"))
      << ws.gaitText()->toPlainText().toStdString();
  EXPECT_TRUE(ws.computeGait());
  EXPECT_FALSE(ws.gaitResultsStale());
  EXPECT_TRUE(ws.gaitText()->toPlainText().startsWith("Gait parameters of 15.36 – 25.36 s"));
  // A typed start past the end moves the end and keeps the width (not clamped).
  ws.setRange(0.0, 5.0);
  ws.findChild<QDoubleSpinBox*>("rangeFrom")->setValue(12.0);
  EXPECT_DOUBLE_EQ(ws.rangeFrom(), 12.0);
  EXPECT_DOUBLE_EQ(ws.rangeTo(), 17.0);
  ws.findChild<QDoubleSpinBox*>("rangeTo")->setValue(3.0);
  // 3 - 5 s, held at the session's start: its first frame's time (the end of
  // the first window, a few ms before or after the first sample) or 0.
  EXPECT_DOUBLE_EQ(ws.rangeFrom(), std::min(0.0, all.time_s.front()));
  EXPECT_DOUBLE_EQ(ws.rangeTo(), 3.0);
  // Too short for a stride: an error or a report, as text; nothing throws.
  ws.setRange(5.0, 5.2);
  ws.computeGait();
  EXPECT_FALSE(ws.gaitText()->toPlainText().isEmpty());

  // BIDS of the session.
  EXPECT_TRUE(ws.exportBids(QString::fromStdString(dir.file("bids"))))
      << ws.lastMessage().toStdString();
  EXPECT_TRUE(std::filesystem::exists(dir.file("bids") + "/dataset_description.json"));
  EXPECT_FALSE(ws.exportBids(QString::fromStdString(dir.file("bids"))));  // not empty

  // Bad files: refused by name; the session stays open.
  const std::string bytes = metrack::test::file_bytes(path);
  {
    std::ofstream cut(dir.file("cut.h5"), std::ios::binary);
    cut << bytes.substr(0, bytes.size() / 2);
  }
  std::ofstream(dir.file("notes.h5")) << "not a session\n";
  for (const std::string& bad : {dir.file("cut.h5"), dir.file("notes.h5"), dir.file("none.h5")}) {
    EXPECT_FALSE(ws.openSession(QString::fromStdString(bad))) << bad;
    EXPECT_TRUE(ws.lastMessage().contains(QString::fromStdString(bad)))
        << ws.lastMessage().toStdString();
    EXPECT_TRUE(ws.hasSession());
    EXPECT_EQ(ws.sessionPath(), QString::fromStdString(path));
  }
  // A jump to an event, when the session has any.
  if (ws.eventsList()->count() > 0) {
    QListWidgetItem* item = ws.eventsList()->item(0);
    const double t = item->data(Qt::UserRole).toDouble();
    emit ws.eventsList()->itemClicked(item);
    EXPECT_NEAR(ws.rangeTo() - ws.rangeFrom(), 10.0, 10.0);
    EXPECT_LE(ws.rangeFrom(), t);
    EXPECT_GE(ws.rangeTo(), t);
  }
}

// The statistics of a range are `metrack evaluate`'s for it: a simulated
// recording (audio and optical reference) replayed into a session, the range
// 5-15 s reviewed, and the CLI's way of getting the same figures run on the
// same files (process --from 5 --to 15, then evaluate against the
// reference.tsv). Equal per pair to the distances TSV's 7 decimals.
TEST(ReviewWorkspace, RangeStatisticsEqualMetrackEvaluateOnTheSameRange) {
  const metrack::test::TempDir dir;
  metrack::io::SimulateOptions sim;
  sim.duration_s = 20.0;
  sim.out_dir = dir.file("rec");
  const auto files = metrack::io::run_simulate(sim);
  metrack::io::RecordOptions rec;
  rec.source.kind = metrack::io::SourceKind::kReplay;
  rec.source.replay_path = files.audio_path;
  rec.source.rig_path = files.rig_path;
  rec.source.reference_path = files.reference_path;
  rec.out_path = dir.file("walk.h5");
  rec.raw = false;
  ASSERT_TRUE(metrack::io::run_record(rec).closed_cleanly);

  ReviewWorkspace ws;
  ASSERT_TRUE(ws.openSession(QString::fromStdString(rec.out_path)))
      << ws.lastMessage().toStdString();
  ws.setRange(5.0, 15.0);
  const auto stats = ws.rangeStatistics();

  metrack::io::ProcessOptions proc;
  proc.rig_path = files.rig_path;
  proc.audio_path = files.audio_path;
  proc.from_s = 5.0;
  proc.to_s = 15.0;
  proc.out_path = dir.file("range.tsv");
  metrack::io::run_process(proc);
  metrack::io::EvaluateOptions ev;
  ev.rig_path = files.rig_path;
  ev.distances_path = proc.out_path;
  ev.reference_path = files.reference_path;
  const auto report = metrack::io::run_evaluate(ev);
  ASSERT_EQ(report.summary.pairs.size(), stats.size());
  for (std::size_t p = 0; p < stats.size(); ++p) {
    const auto& want = report.summary.pairs[p];
    ASSERT_GT(want.count, 900u) << p;
    EXPECT_EQ(stats[p].count, want.count) << report.pairs[p];
    EXPECT_NEAR(stats[p].mae_m, want.mae_m, 1e-7) << report.pairs[p];
    EXPECT_NEAR(stats[p].rmse_m, want.rmse_m, 1e-7) << report.pairs[p];
    EXPECT_NEAR(stats[p].mean_error_m, want.mean_error_m, 1e-7) << report.pairs[p];
  }
}

// A range longer than 4000 frames is drawn min/max-decimated; the overview of
// a longer session comes from the envelope pyramid.
TEST(ReviewWorkspace, ALongRangeIsDecimatedForDrawing) {
  const metrack::test::TempDir dir;
  const std::string path = record_gait(dir, 90.0);
  ReviewWorkspace ws;
  ASSERT_TRUE(ws.openSession(QString::fromStdString(path))) << ws.lastMessage().toStdString();
  ws.setRange(0.0, 90.0);
  EXPECT_GT(ws.rangeFrames(), 8000);
  for (int p = 0; p < 8; ++p) {
    const int n = ws.pairPlot(p)->pointCount(ws.distanceCurve());
    EXPECT_GT(n, 1000) << p;
    EXPECT_LE(n, 4000) << p;
    EXPECT_LE(ws.pairPlot(p)->pointCount(ws.referenceCurve()), 4000) << p;
  }
  EXPECT_GT(ws.overviewColumns(), 100);
  EXPECT_LE(ws.overviewColumns(), 1000);
  // Shifted past the end: clamped to the session.
  ws.setRange(80.0, 200.0);
  EXPECT_DOUBLE_EQ(ws.rangeFrom(), 80.0);
  EXPECT_LE(ws.rangeTo(), 90.1);
}

// A .h5 dropped onto the window opens; the recent list keeps it first.
TEST(ReviewWorkspace, ADroppedSessionOpens) {
  const metrack::test::TempDir dir;
  const std::string path = record_gait(dir, 5.0);
  ReviewWorkspace ws;
  QMimeData mime;
  mime.setUrls({QUrl::fromLocalFile(QString::fromStdString(path))});
  QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(&ws, &enter);
  EXPECT_TRUE(enter.isAccepted());
  QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(&ws, &drop);
  EXPECT_TRUE(ws.hasSession()) << ws.lastMessage().toStdString();
  EXPECT_EQ(ws.sessionPath(), QString::fromStdString(path));
  ASSERT_FALSE(ws.recentFiles().isEmpty());
  EXPECT_EQ(ws.recentFiles().front(), QFileInfo(QString::fromStdString(path)).absoluteFilePath());
  EXPECT_LE(ws.recentFiles().size(), 8);
  // A 5 s session: the default range is all of it.
  EXPECT_LE(ws.rangeTo(), 5.1);
  EXPECT_GT(ws.rangeFrames(), 400);
}

// Every menu item that works on a session is disabled until one is open (they
// did nothing before), and enabled once one is.
TEST(ReviewWorkspace, SessionMenuItemsNeedAnOpenSession) {
  const metrack::test::TempDir dir;
  // Raw samples, so that Play from here may be enabled too (a --no-raw
  // session keeps it disabled, ReviewWorkspace::canPlay).
  const std::string path = dir.file("walk.h5");
  ASSERT_TRUE(metrack::test::record_sim_session({.path = path, .seconds = 5.0, .raw = true})
                  .closed_cleanly);
  ReviewWorkspace ws;
  const auto session_items = [&] {
    QList<QAction*> items;
    for (QMenu* m : ws.workspaceMenus())
      for (QAction* a : m->actions())
        if (!a->isSeparator() && !a->menu() && !a->text().contains("Open")) items << a;
    return items;
  };
  ASSERT_GE(session_items().size(), 5);  // CSV, BIDS, report, play, annotate
  for (QAction* a : session_items()) EXPECT_FALSE(a->isEnabled()) << a->text().toStdString();
  ASSERT_TRUE(ws.openSession(QString::fromStdString(path))) << ws.lastMessage().toStdString();
  for (QAction* a : session_items()) EXPECT_TRUE(a->isEnabled()) << a->text().toStdString();
}

TEST(ReviewWorkspace, IsTheShellsFourthMode) {
  metrack::ui::ShellWindow shell;
  shell.show();
  QStringList modes;
  for (QAction* a : shell.modeBar()->actions()) modes << a->text();
  EXPECT_EQ(modes, QStringList({"Live", "Characterize", "Calibrate", "Review"}));
  EXPECT_EQ(shell.modeBar()->actions().at(3)->toolTip(),
            "Review a recorded session: overview, statistics, gait, exports");
  ASSERT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kReview));
  EXPECT_EQ(shell.workspace(metrack::ui::ShellWindow::kReview), shell.review());
  EXPECT_EQ(shell.review()->workspaceTitle(), "Review");
  QStringList menus;
  for (QAction* a : shell.menuBar()->actions()) menus << a->text();
  EXPECT_EQ(menus, QStringList({"&File", "&Workspace", "&Review"}));
  EXPECT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kLive));  // never asks: it never records
}

// Play from here (issue 12): the shell's Live workspace replays the session
// from the range's start, at 1x, through the engine; the frames it shows from
// that moment are the recorded ones (the session's own calibration, the
// carriers at the recording's sample index, a pre-roll). A session without
// raw samples cannot be played and says why.
TEST(ReviewWorkspace, PlayFromHereReplaysTheSessionInLiveFromThatMoment) {
  const metrack::test::TempDir dir;
  const std::string path = dir.file("raw.h5");
  ASSERT_TRUE(metrack::test::record_sim_session({.path = path, .seconds = 9.0, .raw = true})
                  .closed_cleanly);
  const metrack::io::SessionData recorded = metrack::io::SessionReader(path).read_all();
  metrack::ui::ShellWindow shell;
  shell.show();
  ASSERT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kReview));
  ReviewWorkspace* ws = shell.review();
  ASSERT_TRUE(ws->openSession(QString::fromStdString(path))) << ws->lastMessage().toStdString();
  EXPECT_TRUE(ws->canPlay());
  ws->setRange(6.0, 8.0);
  std::vector<std::pair<double, std::vector<double>>> seen;
  shell.live()->setResultObserver([&](const metrack::FrameResult& r, const std::vector<double>&) {
    std::vector<double> d;
    for (const auto& p : r.pairs) d.push_back(p.valid ? p.distance_m : std::nan(""));
    seen.emplace_back(r.time_s, d);
  });
  ASSERT_TRUE(ws->playFromRangeStart());
  EXPECT_EQ(shell.currentIndex(), metrack::ui::ShellWindow::kLive);
  ASSERT_TRUE(
      metrack::test::wait_until([&] { return !seen.empty() && seen.back().first > 6.6; }, 15000));
  shell.live()->stop();
  // It started at the range's start (a pre-roll before it), not at 0 ...
  EXPECT_GT(seen.front().first, 5.5);
  EXPECT_LT(seen.front().first, 6.0);
  // ... and from there on shows what was recorded.
  int compared = 0;
  for (const auto& [t, d] : seen) {
    if (t < 6.0) continue;
    const auto it = std::lower_bound(recorded.time_s.begin(), recorded.time_s.end(), t - 1e-9);
    ASSERT_NE(it, recorded.time_s.end());
    const std::size_t k = static_cast<std::size_t>(it - recorded.time_s.begin());
    ASSERT_NEAR(recorded.time_s[k], t, 1e-9);
    for (std::size_t p = 0; p < d.size(); ++p) {
      const double want = recorded.distance_m[p][k];
      if (std::isnan(want))
        EXPECT_TRUE(std::isnan(d[p])) << "pair " << p << " at " << t;
      else
        EXPECT_NEAR(d[p], want, 1e-9) << "pair " << p << " at " << t;
    }
    ++compared;
  }
  EXPECT_GT(compared, 20);

  // Frames only: nothing to replay, said so, the button disabled.
  const std::string frames_only = dir.file("frames.h5");
  ASSERT_TRUE(
      metrack::test::record_sim_session({.path = frames_only, .seconds = 2.0}).closed_cleanly);
  ASSERT_TRUE(shell.switchTo(metrack::ui::ShellWindow::kReview));
  ASSERT_TRUE(ws->openSession(QString::fromStdString(frames_only)));
  EXPECT_FALSE(ws->canPlay());
  EXPECT_FALSE(ws->playFromRangeStart());
  EXPECT_TRUE(ws->lastMessage().contains("no raw samples")) << ws->lastMessage().toStdString();
  EXPECT_EQ(shell.currentIndex(), metrack::ui::ShellWindow::kReview);
}

// An annotation's author is the operator the record dialog remembers, else
// the name Annotate asked for once; it is stored in the sidecar.
TEST(ReviewWorkspace, AnAnnotationsAuthorIsTheOperator) {
  const metrack::test::TempDir dir;
  const std::string path = record_gait(dir, 5.0);
  QSettings settings;
  settings.remove("record/operator");
  settings.setValue("review/author", "AB");  // answered once, earlier
  ReviewWorkspace ws;
  ASSERT_TRUE(ws.openSession(QString::fromStdString(path)));
  ASSERT_TRUE(ws.addAnnotation("first", 1.0, 0.0));
  settings.setValue("record/operator", "JD");  // the record dialog's operator
  ASSERT_TRUE(ws.addAnnotation("second", 2.0, 0.0));
  settings.remove("record/operator");
  settings.remove("review/author");
  ReviewWorkspace again;  // what the sidecar holds
  ASSERT_TRUE(again.openSession(QString::fromStdString(path)));
  const auto& stored = again.annotations();
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_EQ(stored[0].author, "AB");
  EXPECT_EQ(stored[1].author, "JD");
}

// Annotations and the three exports, as a user makes them from the
// workspace: the annotation goes beside the session (never into it) and
// comes back when the session is opened again; the CSV, the BIDS dataset
// (stride events and the annotation among its events, as `metrack export
// --bids` writes them) and the clinician report (its text holds the
// subject) are written; an existing output is refused and left alone.
TEST(ReviewWorkspace, AnnotatesAndExportsTheRangeInAllThreeFormats) {
  const metrack::test::TempDir dir;
  const std::string path = record_gait(dir, 20.0);
  const std::string bytes = metrack::test::file_bytes(path);
  {
    ReviewWorkspace ws;
    ASSERT_TRUE(ws.openSession(QString::fromStdString(path)));
    ws.setRange(4.0, 14.0);
    ASSERT_TRUE(ws.addAnnotation("subject stumbled", 7.5, 0.0)) << ws.lastMessage().toStdString();
    EXPECT_FALSE(ws.addAnnotation("   ", 8.0, 0.0));
    bool listed = false;
    for (int i = 0; i < ws.eventsList()->count(); ++i)
      listed |= ws.eventsList()->item(i)->text().contains("✎ subject stumbled");
    EXPECT_TRUE(listed);

    const QString csv = QString::fromStdString(dir.file("range.csv"));
    ASSERT_TRUE(ws.exportCsv(csv)) << ws.lastMessage().toStdString();
    const QString bids = QString::fromStdString(dir.file("bids"));
    ASSERT_TRUE(ws.exportBids(bids)) << ws.lastMessage().toStdString();
    const QString pdf = QString::fromStdString(dir.file("report.pdf"));
    ASSERT_TRUE(ws.exportReport(pdf)) << ws.lastMessage().toStdString();

    EXPECT_NE(metrack::test::file_bytes(csv.toStdString()).find("time_s"), std::string::npos);
    std::string events;
    for (const auto& e : std::filesystem::recursive_directory_iterator(bids.toStdString()))
      if (e.path().string().ends_with("_events.tsv")) events = metrack::test::file_bytes(e.path());
    EXPECT_NE(events.find("annotation: subject stumbled"), std::string::npos) << events;
    EXPECT_NE(events.find("stride left"), std::string::npos);
    const auto text = metrack::test::run_program(std::string(METRACK_PDFTOTEXT) + " '" +
                                                 pdf.toStdString() + "' -");
    ASSERT_EQ(text.exit_code, 0) << text.output;
    EXPECT_NE(text.output.find("P01"), std::string::npos) << text.output;

    // Again without force: refused, the files as they were.
    const std::string csv_bytes = metrack::test::file_bytes(csv.toStdString());
    const std::string pdf_bytes = metrack::test::file_bytes(pdf.toStdString());
    EXPECT_FALSE(ws.exportCsv(csv));
    EXPECT_FALSE(ws.exportReport(pdf));
    EXPECT_FALSE(ws.busy());  // refused by name, before the session is read
    EXPECT_TRUE(ws.lastMessage().contains("report.pdf")) << ws.lastMessage().toStdString();
    EXPECT_FALSE(ws.exportBids(bids));
    EXPECT_EQ(metrack::test::file_bytes(csv.toStdString()), csv_bytes);
    EXPECT_EQ(metrack::test::file_bytes(pdf.toStdString()), pdf_bytes);
    // Never over the session itself.
    EXPECT_FALSE(ws.exportReport(QString::fromStdString(path), true));
    EXPECT_FALSE(ws.busy());
  }
  EXPECT_EQ(metrack::test::file_bytes(path), bytes);  // the recording untouched
  ReviewWorkspace again;
  ASSERT_TRUE(again.openSession(QString::fromStdString(path)));
  ASSERT_EQ(again.annotations().size(), 1u);
  EXPECT_EQ(again.annotations()[0].label, "subject stumbled");
  EXPECT_DOUBLE_EQ(again.annotations()[0].onset_s, 7.5);
}

}  // namespace

namespace {

// Review's "Export BIDS…": a dialog of its own that takes a folder that does
// not exist yet, the dataset's name and authors (into dataset_description.json,
// as `export --bids --name --author`), and for a folder with files in it an
// explicit "Replace the dataset's files in <folder>?" before it writes.
TEST(ReviewWorkspace, BidsExportDialogTakesANewFolderNameAndAuthors) {
  using metrack::ui::BidsExportDialog;
  const metrack::test::TempDir dir;
  // The folder's checks, by name.
  EXPECT_TRUE(BidsExportDialog::folderProblem(QString::fromStdString(dir.file("new"))).isEmpty());
  EXPECT_TRUE(
      BidsExportDialog::folderProblem(QString::fromStdString(dir.path().string())).isEmpty());
  const QString orphan = QString::fromStdString(dir.file("missing/new"));
  EXPECT_TRUE(
      BidsExportDialog::folderProblem(orphan).contains(QString::fromStdString(dir.file("missing"))))
      << BidsExportDialog::folderProblem(orphan).toStdString();
  std::ofstream(dir.file("a_file")) << "x\n";
  EXPECT_TRUE(BidsExportDialog::folderProblem(QString::fromStdString(dir.file("a_file")))
                  .contains("is a file"));
  {
    BidsExportDialog d(orphan);
    EXPECT_FALSE(d.windowTitle().contains("new or empty"));
    EXPECT_FALSE(d.exportButton()->isEnabled());
    d.folderEdit()->setText(QString::fromStdString(dir.file("new")));
    EXPECT_TRUE(d.exportButton()->isEnabled());
    d.authorsEdit()->setPlainText("  J. Doe \n\nA. Roe\n");
    EXPECT_EQ(d.authors(), (QStringList{"J. Doe", "A. Roe"}));
  }

  const std::string path = record_gait(dir, 20.0);
  ReviewWorkspace ws;
  ws.show();
  ASSERT_TRUE(ws.openSession(QString::fromStdString(path))) << ws.lastMessage().toStdString();
  const QString out = QString::fromStdString(dir.file("study/bids"));
  std::filesystem::create_directory(dir.file("study"));
  auto fill = [out](BidsExportDialog* d) {
    d->folderEdit()->setText(out);
    d->nameEdit()->setText("Treadmill study");
    d->authorsEdit()->setPlainText("J. Doe\nA. Roe");
    d->exportButton()->click();
  };
  when_modal<BidsExportDialog>(fill);
  ws.askBidsExport();
  const std::string description_path = out.toStdString() + "/dataset_description.json";
  ASSERT_TRUE(std::filesystem::exists(description_path)) << ws.lastMessage().toStdString();
  const auto description = nlohmann::json::parse(metrack::test::file_bytes(description_path));
  EXPECT_EQ(description.value("Name", ""), "Treadmill study");
  EXPECT_EQ(description["Authors"], (nlohmann::json{"J. Doe", "A. Roe"}));

  // Not empty now: without a yes nothing is written, and the refusal does not
  // talk about a "force" the studio has no control for.
  std::ofstream(out.toStdString() + "/lab_notes.txt") << "kept\n";
  EXPECT_FALSE(ws.exportBids(out));
  EXPECT_TRUE(ws.lastMessage().contains(out)) << ws.lastMessage().toStdString();
  EXPECT_FALSE(ws.lastMessage().contains("force", Qt::CaseInsensitive))
      << ws.lastMessage().toStdString();

  // Through the dialog: the question names the folder; Cancel leaves it, Yes replaces the
  // dataset's files (a new name here) and leaves the other files.
  QString question;
  auto answer = [&question](QMessageBox::StandardButton b) {
    return [&question, b](QMessageBox* box) {
      question = box->text();
      box->button(b)->click();
    };
  };
  when_modal<BidsExportDialog>(fill);
  when_modal<QMessageBox>(answer(QMessageBox::Cancel));
  ws.askBidsExport();
  EXPECT_TRUE(question.contains("Replace the dataset's files in " + out)) << question.toStdString();
  EXPECT_EQ(nlohmann::json::parse(metrack::test::file_bytes(description_path)), description);

  question.clear();
  when_modal<BidsExportDialog>([out](BidsExportDialog* d) {
    d->folderEdit()->setText(out);
    d->nameEdit()->setText("Second study");
    d->exportButton()->click();
  });
  when_modal<QMessageBox>(answer(QMessageBox::Yes));
  ws.askBidsExport();
  EXPECT_TRUE(question.contains(out)) << question.toStdString();
  EXPECT_EQ(nlohmann::json::parse(metrack::test::file_bytes(description_path)).value("Name", ""),
            "Second study")
      << ws.lastMessage().toStdString();
  EXPECT_EQ(metrack::test::file_bytes(out.toStdString() + "/lab_notes.txt"), "kept\n");
}

}  // namespace

namespace {

// Review's "Export gait CSV…" writes what `metrack export --gait-csv --from
// --to` writes for the same range: the same bytes.
TEST(ReviewWorkspace, GaitCsvIsTheCliGaitCsvByteForByte) {
  const metrack::test::TempDir dir;
  const std::string path = record_gait(dir, 30.0);
  ReviewWorkspace ws;
  ws.show();
  ASSERT_TRUE(ws.openSession(QString::fromStdString(path))) << ws.lastMessage().toStdString();
  ws.setRange(5.0, 25.0);
  const QString gui = QString::fromStdString(dir.file("gui_gait.csv"));
  ASSERT_TRUE(ws.exportGaitCsv(gui)) << ws.lastMessage().toStdString();
  const auto cli = metrack::test::run("export --session '" + path + "' --gait-csv '" +
                                      dir.file("cli_gait.csv") + "' --from 5 --to 25");
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  const std::string bytes = metrack::test::file_bytes(gui.toStdString());
  EXPECT_EQ(bytes, metrack::test::file_bytes(dir.file("cli_gait.csv")));
  EXPECT_NE(bytes.find("cadence"), std::string::npos) << bytes;
  // An existing file: refused without force and left as it was; replaced with it.
  EXPECT_FALSE(ws.exportGaitCsv(gui));
  EXPECT_EQ(metrack::test::file_bytes(gui.toStdString()), bytes);
  ws.setRange(0.0, 30.0);
  EXPECT_TRUE(ws.exportGaitCsv(gui, true)) << ws.lastMessage().toStdString();
  EXPECT_NE(metrack::test::file_bytes(gui.toStdString()), bytes);
  // The button and the File menu's action are there.
  EXPECT_NE(ws.findChild<QPushButton*>("gaitCsvButton"), nullptr);
  bool in_menu = false;
  for (QAction* a : ws.menuBar()->actions())
    if (a->menu())
      for (QAction* b : a->menu()->actions())
        in_menu |= b->text().remove(QLatin1Char('&')).contains("gait CSV");
  EXPECT_TRUE(in_menu);
}

}  // namespace
