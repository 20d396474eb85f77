// metrack-studio at the screen sizes labs have
// (docs/dev/decisions/0043-layout-at-lab-screen-sizes.md): every workspace
// laid out at 1024x700, 1366x768 and 1920x1080 (and, built as
// metrack_ui_layout_dpr2_tests, at a device pixel ratio of 2), offscreen. The
// checks walk every widget the window shows, so a widget added later is
// checked too; each tab of every tab widget and every dock behind a dock tab
// is shown in turn. A layout fails when
//   - the window needs more than the screen (its minimum size is larger),
//   - a QLabel, QPushButton, QCheckBox or QRadioButton shows less than its
//     text needs (a button: its text's width), unless it is an ElidedLabel,
//     whose tooltip is the whole text while it is elided,
//   - a button is not wholly inside the window (a scroll area's viewport
//     counts as inside: it scrolls to it), or a toolbar action sits in the
//     toolbar's extension menu,
//   - a plot (ui/plots/plot_widget.h) shows less than kMinPlotWidth x
//     kMinPlotHeight, or its x tick labels run together.
#include <iterator>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <QAbstractButton>
#include <QAbstractScrollArea>
#include <QApplication>
#include <QCheckBox>
#include <QDialog>
#include <QDockWidget>
#include <QHelpEvent>
#include <QLabel>
#include <QMainWindow>
#include <QPushButton>
#include <QRadioButton>
#include <QScreen>
#include <QTabBar>
#include <QTabWidget>
#include <QTest>
#include <QToolBar>
#include <QToolTip>
#include <QWidgetAction>
#include <QWizard>

#include "tests/support/qt_wait.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"
#include "ui/calibrate/calibrate_workspace.h"
#include "ui/characterize/characterize_workspace.h"
#include "ui/live/live_workspace.h"
#include "ui/plots/plot_widget.h"
#include "ui/review/review_workspace.h"
#include "ui/shell/shell_window.h"
#include "ui/widgets/elided_label.h"

#ifndef METRACK_LAYOUT_SCALE
#define METRACK_LAYOUT_SCALE 1
#endif
#if METRACK_LAYOUT_SCALE == 2
#define LAYOUT_SUITE StudioLayoutAtPixelRatio2
#else
#define LAYOUT_SUITE StudioLayout
#endif

namespace {

// The smallest plot that still reads (decision 0043): two y ticks with
// labels and five x ticks whose labels do not run together.
constexpr int kMinPlotWidth = 240;
constexpr int kMinPlotHeight = 140;
constexpr int kMinTickLabelGap = 6;  // px between neighbouring x tick labels

struct ScreenSize {
  int width, height;
};
constexpr ScreenSize kSizes[] = {{1024, 700}, {1366, 768}, {1920, 1080}};

// A name for a widget in a finding: its class, object name, text, and the
// object names of its ancestors up to the window.
QString describe(const QWidget* w) {
  QString path;
  for (const QWidget* p = w; p && !p->isWindow(); p = p->parentWidget())
    if (!p->objectName().isEmpty() && !p->objectName().startsWith("qt_"))
      path = p->objectName() + (path.isEmpty() ? "" : "/" + path);
  QString text;
  if (auto* l = qobject_cast<const QLabel*>(w)) text = l->text();
  if (auto* b = qobject_cast<const QAbstractButton*>(w)) text = b->text();
  if (text.size() > 60) text = text.left(57) + "...";
  return QString("%1 %2 \"%3\"").arg(w->metaObject()->className(), path, text);
}

// The part of `w` that can be seen in its window, in w's coordinates, with
// a scroll area's viewport counting as wholly visible (it scrolls). Empty
// when none of it can.
QRect visible_part(const QWidget* w) {
  QRect r = w->rect();  // in c's coordinates while walking up
  for (const QWidget* c = w; !c->isWindow() && c->parentWidget(); c = c->parentWidget()) {
    const QWidget* p = c->parentWidget();
    auto* area = qobject_cast<const QAbstractScrollArea*>(p->parentWidget());
    if (area && area->viewport() == p) {
      // It scrolls into view: what can be seen is at most the viewport.
      r = QRect(QPoint(0, 0), r.size().boundedTo(p->size()));
      continue;
    }
    r.translate(c->pos());
    r &= p->rect();
    if (r.isEmpty()) return {};
  }
  return r;  // in the window's coordinates
}

class LayoutChecker {
 public:
  explicit LayoutChecker(QString where) : where_(std::move(where)) {}

  void check(QWidget* window) {
    QApplication::processEvents();
    QTest::qWait(30);  // layouts settle, timers redraw
    for (QWidget* w : window->findChildren<QWidget*>()) {
      if (w->window() != window || !w->isVisible()) continue;
      const QRect part = visible_part(w);
      if (part.isEmpty()) continue;  // a dock behind a tab, a hidden page
      checkText(w, part);
      checkReach(w, part);
      checkPlot(w, part);
    }
    for (QToolBar* bar : window->findChildren<QToolBar*>()) {
      if (bar->window() != window || !bar->isVisible() || visible_part(bar).isEmpty()) continue;
      for (QAction* a : bar->actions()) {
        if (a->isSeparator() || !a->isVisible()) continue;
        QWidget* aw = bar->widgetForAction(a);
        if (!aw || !aw->isVisible())
          add(QString("toolbar %1: \"%2\" is in the extension menu (\u00bb)")
                  .arg(bar->objectName(), a->text().isEmpty() && qobject_cast<QWidgetAction*>(a)
                                              ? QString("a widget")
                                              : a->text()));
      }
    }
  }

  // Checks the window as it is, then with each tab of each tab widget and
  // each dock behind a dock tab shown in turn (then as it was).
  void checkEveryTab(QWidget* window) {
    check(window);
    for (QTabWidget* tabs : window->findChildren<QTabWidget*>()) {
      if (tabs->window() != window || !tabs->isVisible() || visible_part(tabs).isEmpty()) continue;
      const int was = tabs->currentIndex();
      for (int i = 0; i < tabs->count(); ++i) {
        if (i == was || !tabs->isTabEnabled(i)) continue;
        tabs->setCurrentIndex(i);
        check(window);
      }
      tabs->setCurrentIndex(was);
    }
    std::vector<QDockWidget*> raised;
    for (QDockWidget* dock : window->findChildren<QDockWidget*>()) {
      if (dock->window() != window || !dock->isVisible() || !visible_part(dock).isEmpty()) continue;
      auto* main = qobject_cast<QMainWindow*>(dock->parentWidget());
      if (!main || main->tabifiedDockWidgets(dock).isEmpty()) continue;
      QDockWidget* front = nullptr;  // the one shown now, to raise again
      for (QDockWidget* other : main->tabifiedDockWidgets(dock))
        if (!visible_part(other).isEmpty()) front = other;
      dock->raise();
      check(window);
      if (front) front->raise();
    }
    QApplication::processEvents();
  }

  const std::set<QString>& findings() const { return findings_; }
  QString report() const {
    QString s;
    for (const QString& f : findings_) s += "  " + f + "\n";
    return s;
  }

 private:
  void add(const QString& finding) { findings_.insert(where_ + ": " + finding); }

  void checkText(QWidget* w, const QRect& part) {
    if (auto* elided = dynamic_cast<metrack::ui::ElidedLabel*>(w)) {
      if (elided->elided() && !elided->tip().startsWith(elided->text()))
        add(describe(w) + " is elided without its text as tooltip");
      return;
    }
    if (auto* label = qobject_cast<QLabel*>(w)) {
      if (label->text().isEmpty()) return;
      if (label->wordWrap()) {
        const int need = label->heightForWidth(label->width());
        if (need > label->height() + 1 || need > part.height() + 1)
          add(QString("%1 needs %2 px height, has %3 (visible %4)")
                  .arg(describe(w)).arg(need).arg(label->height()).arg(part.height()));
        return;
      }
      const int need = label->sizeHint().width();
      if (need > label->width() + 1 || need > part.width() + 1)
        add(QString("%1 needs %2 px, has %3 (visible %4)")
                .arg(describe(w)).arg(need).arg(label->width()).arg(part.width()));
      return;
    }
    if (auto* b = qobject_cast<QPushButton*>(w)) {
      // Its text and icon inside its frame (not the size hint: the style
      // widens every text button to 80 px, and "…" fits in less).
      if (b->text().isEmpty()) return;
      int need = b->fontMetrics().size(Qt::TextShowMnemonic, b->text()).width() + 4;
      if (!b->icon().isNull()) need += b->iconSize().width() + 4;
      if (need > b->width() + 1)
        add(QString("%1 needs %2 px, has %3").arg(describe(w)).arg(need).arg(b->width()));
      return;
    }
    if (qobject_cast<QCheckBox*>(w) || qobject_cast<QRadioButton*>(w)) {
      auto* b = static_cast<QAbstractButton*>(w);
      if (b->text().isEmpty()) return;
      const int need = b->sizeHint().width();
      if (need > b->width() + 1)
        add(QString("%1 needs %2 px, has %3").arg(describe(w)).arg(need).arg(b->width()));
    }
  }

  void checkReach(QWidget* w, const QRect& part) {
    if (!qobject_cast<QAbstractButton*>(w) || qobject_cast<QTabBar*>(w->parentWidget())) return;
    if (part.width() + 1 < std::min(w->width(), w->window()->width()) ||
        part.height() + 1 < std::min(w->height(), w->window()->height()))
      add(QString("%1 is cut by its window: %2x%3 of %4x%5 visible")
              .arg(describe(w))
              .arg(part.width())
              .arg(part.height())
              .arg(w->width())
              .arg(w->height()));
  }

  void checkPlot(QWidget* w, const QRect& part) {
    if (!qobject_cast<metrack::ui::PlotWidget*>(w)) return;
    auto* plot = static_cast<metrack::ui::PlotWidget*>(w);
    if (part.width() < kMinPlotWidth || part.height() < kMinPlotHeight)
      add(QString("%1 shows %2x%3 px (minimum %4x%5)")
              .arg(describe(w)).arg(part.width()).arg(part.height())
              .arg(kMinPlotWidth).arg(kMinPlotHeight));
    if (const int gap = plot->xTickLabelGapPx(); gap < kMinTickLabelGap)
      add(QString("%1: x tick labels %2 px apart (minimum %3)")
              .arg(describe(w)).arg(gap).arg(kMinTickLabelGap));
  }

  QString where_;
  std::set<QString> findings_;
};

// Why a window is larger than asked: from the window down, the visible child
// that needs the most in the dimension that does not fit, with what it needs.
QString who_needs(const QWidget* window, bool width) {
  QString chain;
  const QWidget* w = window;
  for (int depth = 0; depth < 12; ++depth) {
    const QWidget* widest = nullptr;
    int most = -1;
    for (const QWidget* c : w->findChildren<const QWidget*>(Qt::FindDirectChildrenOnly)) {
      if (!c->isVisibleTo(window) || c->isWindow()) continue;
      const QSize need = c->minimumSize().expandedTo(c->minimumSizeHint());
      const int n = width ? need.width() : need.height();
      if (n > most) most = n, widest = c;
    }
    if (!widest) break;
    chain += QString(" > %1 %2 (%3)")
                 .arg(widest->metaObject()->className(), widest->objectName())
                 .arg(most);
    w = widest;
  }
  return chain;
}

// Lays out `window` at each screen size and runs `check` on it; every
// finding of every size in one failure message.
template <class F>
void at_every_size(QWidget& window, const QString& name, F&& check, int smallest = 0) {
  std::set<QString> all;
  for (int size = smallest; size < static_cast<int>(std::size(kSizes)); ++size) {
    const ScreenSize s = kSizes[size];
    window.resize(s.width, s.height);
    QApplication::processEvents();
    const QString where = QString("%1 at %2x%3").arg(name).arg(s.width).arg(s.height);
    LayoutChecker checker(where);
    if (window.width() > s.width)
      all.insert(QString("%1: the window needs %2 px width:%3")
                     .arg(where).arg(window.width()).arg(who_needs(&window, true)));
    if (window.height() > s.height)
      all.insert(QString("%1: the window needs %2 px height:%3")
                     .arg(where).arg(window.height()).arg(who_needs(&window, false)));
    check(checker);
    all.insert(checker.findings().begin(), checker.findings().end());
  }
  QString text;
  for (const QString& f : all) text += "  " + f + "\n";
  EXPECT_TRUE(all.empty()) << all.size() << " layout findings:\n" << text.toStdString();
}

TEST(LAYOUT_SUITE, LiveRunningTheSimulatedRig) {
  metrack::ui::ShellWindow shell;
  shell.show();
  shell.switchTo(metrack::ui::ShellWindow::kLive);
  metrack::ui::LiveWorkspace* live = shell.live();
  ASSERT_TRUE(live->start()) << live->lastError().toStdString();
  QTest::qWait(2500);  // the coils' nominal and the first values on every view
  at_every_size(shell, "Live", [&](LayoutChecker& c) { c.checkEveryTab(&shell); });
  // Every live view at once (View > Tile all live views): from 1366x768 up
  // (decision 0043); at 1024x700 the views share the window by their tabs.
  live->tileViews();
  at_every_size(shell, "Live, views tiled", [&](LayoutChecker& c) { c.check(&shell); }, 1);
  live->stop();
}

TEST(LAYOUT_SUITE, Characterize) {
  metrack::ui::ShellWindow shell;
  shell.show();
  shell.switchTo(metrack::ui::ShellWindow::kCharacterize);
  at_every_size(shell, "Characterize", [&](LayoutChecker& c) { c.checkEveryTab(&shell); });
}

TEST(LAYOUT_SUITE, EveryCalibrateWizardPage) {
  metrack::ui::ShellWindow shell;
  shell.show();
  shell.switchTo(metrack::ui::ShellWindow::kCalibrate);
  QWizard* wizard = shell.calibrate()->wizard();
  for (const int page : wizard->pageIds()) {
    wizard->setStartId(page);
    wizard->restart();
    at_every_size(shell, QString("Calibrate page %1").arg(page + 1),
                  [&](LayoutChecker& c) { c.checkEveryTab(&shell); });
  }
  wizard->setStartId(metrack::ui::CalibrateWorkspace::kRigPage);
  wizard->restart();
}

TEST(LAYOUT_SUITE, ReviewWithASessionAndItsReportPreview) {
  metrack::test::TempDir dir;
  const std::string session = dir.file("walk.h5");
  metrack::test::record_sim_session(
      {.path = session, .seconds = 30, .subject = "P01", .task = "walk", .operator_name = "JD"});
  metrack::ui::ShellWindow shell;
  shell.show();
  shell.switchTo(metrack::ui::ShellWindow::kReview);
  metrack::ui::ReviewWorkspace* review = shell.review();
  ASSERT_TRUE(review->openSession(QString::fromStdString(session)));
  review->addAnnotation("subject looked at the handrail, then back at the wall ahead", 12.0, 2.0);
  review->setRange(5.0, 25.0);
  ASSERT_TRUE(review->computeGait());
  at_every_size(shell, "Review", [&](LayoutChecker& c) { c.checkEveryTab(&shell); });

  review->previewReport();
  QDialog* preview = nullptr;
  ASSERT_TRUE(metrack::test::wait_until(
      [&] { return (preview = review->findChild<QDialog*>("reportPreview")) != nullptr; }, 20000));
  ASSERT_TRUE(metrack::test::wait_until([&] { return preview->isVisible(); }, 20000));
  at_every_size(*preview, "Report preview", [&](LayoutChecker& c) { c.checkEveryTab(preview); });
  preview->close();
}

// An elided label's tooltip is its whole text as it is now, after setText()
// too, with its own tooltip below; a label that fits shows only its own.
TEST(LAYOUT_SUITE, AnElidedLabelsTooltipIsItsWholeText) {
  QWidget window;
  auto* label = new metrack::ui::ElidedLabel("7425 Hz · shunt ch 12 · a long placement", &window);
  label->setToolTip("the carrier and its shunt input");
  label->setGeometry(0, 0, 60, 20);
  window.resize(200, 40);
  window.show();
  QApplication::processEvents();
  ASSERT_TRUE(label->elided());
  EXPECT_EQ(label->tip(),
            "7425 Hz · shunt ch 12 · a long placement\nthe carrier and its shunt input");
  label->setText("7450 Hz · shunt ch 13 · another placement");
  EXPECT_TRUE(label->tip().startsWith("7450 Hz · shunt ch 13 · another placement"));
  QHelpEvent help(QEvent::ToolTip, QPoint(5, 5), label->mapToGlobal(QPoint(5, 5)));
  QApplication::sendEvent(label, &help);
  EXPECT_EQ(QToolTip::text(), label->tip());
  label->setText("7 Hz");
  EXPECT_FALSE(label->elided());
  EXPECT_EQ(label->tip(), "the carrier and its shunt input");
}

}  // namespace

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
#if METRACK_LAYOUT_SCALE == 2
  qputenv("QT_SCALE_FACTOR", "2");  // before QApplication: every window at ratio 2
#endif
  metrack::test::TempDir config;
  qputenv("XDG_CONFIG_HOME", QByteArray::fromStdString(config.path().string()));
  QApplication application(argc, argv);
  QApplication::setOrganizationName("metrack-test");
  QApplication::setApplicationName("metrack-studio-layout-test");
#if METRACK_LAYOUT_SCALE == 2
  if (qApp->devicePixelRatio() < 2.0) {
    qCritical("QT_SCALE_FACTOR=2 gave a device pixel ratio of %g", qApp->devicePixelRatio());
    return 1;
  }
#endif
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
