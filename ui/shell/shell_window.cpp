#include "ui/shell/shell_window.h"

#include <QCloseEvent>
#include <QMenuBar>
#include <QMessageBox>
#include <QSettings>

#include "ui/calibrate/calibrate_workspace.h"
#include "ui/characterize/characterize_workspace.h"
#include "ui/live/live_workspace.h"
#include "ui/review/review_workspace.h"
#include "ui/live/source_panel.h"

namespace metrack::ui {

ShellWindow::ShellWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("metrack-studio");
  stack_ = new QStackedWidget(this);
  setCentralWidget(stack_);
  live_ = new LiveWorkspace;
  characterize_ = new CharacterizeWorkspace;
  calibrate_ = new CalibrateWorkspace;
  review_ = new ReviewWorkspace;
  for (QMainWindow* w :
       {static_cast<QMainWindow*>(live_), static_cast<QMainWindow*>(characterize_),
        static_cast<QMainWindow*>(calibrate_), static_cast<QMainWindow*>(review_)}) {
    w->setWindowFlags(Qt::Widget);  // embedded, not a window of its own
    w->menuBar()->hide();           // its menus appear in the shell's bar
    stack_->addWidget(w);
    windows_.push_back(w);
  }

  mode_bar_ = new QToolBar("Workspaces", this);
  mode_bar_->setObjectName("modeBar");
  mode_bar_->setMovable(false);
  mode_bar_->setFloatable(false);
  mode_bar_->setToolButtonStyle(Qt::ToolButtonTextOnly);
  mode_bar_->setStyleSheet(
      "QToolBar#modeBar { background: #2b2f36; spacing: 2px; padding: 4px 2px; }"
      "QToolBar#modeBar QToolButton { color: #d8dce3; padding: 10px 8px; min-width: 84px;"
      " border: none; }"
      "QToolBar#modeBar QToolButton:checked { background: #3d6fb6; color: white; }");
  addToolBar(Qt::LeftToolBarArea, mode_bar_);
  modes_ = new QActionGroup(this);
  modes_->setExclusive(true);
  // The workspace menu sits after the current workspace's File menu.
  workspace_menu_ = new QMenu("&Workspace", this);
  QMenu* ws = workspace_menu_;
  const QStringList names = {"Live", "Characterize", "Calibrate", "Review"};
  const QStringList tips = {
      "Operate an experiment live: distances, coils, spectra, recording",
      "Characterize a new sensor on the Helmholtz-coil bench",
      "Calibrate the rig against the optical reference: record, align, train, save",
      "Review a recorded session: overview, statistics, gait, exports"};
  for (int i = 0; i < names.size(); ++i) {
    QAction* a = mode_bar_->addAction(names[i]);
    a->setObjectName("mode" + names[i]);
    a->setCheckable(true);
    a->setShortcut(QKeySequence(Qt::CTRL | static_cast<Qt::Key>(Qt::Key_1 + i)));
    a->setToolTip(tips[i]);
    modes_->addAction(a);
    ws->addAction(a);
    connect(a, &QAction::triggered, this, [this, i] {
      if (!switchTo(i)) modes_->actions().at(currentIndex())->setChecked(true);
    });
  }

  QSettings settings;
  restoreGeometry(settings.value("shell/geometry").toByteArray());
  const int last = settings.value("shell/workspace", kLive).toInt();
  stack_->setCurrentIndex(last == kCharacterize || last == kCalibrate || last == kReview ? last
                                                                                         : kLive);
  // Apply: the Live workspace takes the new calibration and runs with it, or,
  // declined or failed, stays as it was (LiveWorkspace::applyCalibration).
  connect(calibrate_, &CalibrateWorkspace::calibrationApplied, this, [this](const QString& path) {
    if (switchTo(kLive)) live_->applyCalibration(path);
  });
  // Play from here: Live replays the reviewed session from that moment.
  connect(review_, &ReviewWorkspace::playRequested, this,
          [this](const QString& path, double from_s) {
            if (switchTo(kLive)) live_->playSession(path, from_s);
          });
  modes_->actions().at(currentIndex())->setChecked(true);
  showMenusOf(currentIndex());
}

ShellWindow::~ShellWindow() = default;

Workspace* ShellWindow::workspace(int index) const {
  if (index == kLive) return live_;
  if (index == kCharacterize) return characterize_;
  if (index == kCalibrate) return calibrate_;
  if (index == kReview) return review_;
  return nullptr;
}

bool ShellWindow::switchTo(int index) {
  if (index == currentIndex() || !workspace(index)) return true;
  Workspace* current = workspace(currentIndex());
  if (current->acquiring()) {
    if (current->recordingData()) {
      const QString text = QString(
                               "%1 is recording. Stop the recording, close its file and "
                               "switch to %2?")
                               .arg(current->workspaceTitle(), workspace(index)->workspaceTitle());
      const bool ok = confirm_ ? confirm_(text)
                               : QMessageBox::question(this, "Recording", text,
                                                       QMessageBox::Yes | QMessageBox::No,
                                                       QMessageBox::No) == QMessageBox::Yes;
      if (!ok) return false;
    }
    current->stopAcquisition();  // one workspace acquires at a time
  }
  stack_->setCurrentIndex(index);
  modes_->actions().at(index)->setChecked(true);
  showMenusOf(index);
  return true;
}

void ShellWindow::showMenusOf(int index) {
  menuBar()->clear();  // removes the actions only; the menus belong to their workspaces
  const QList<QMenu*> menus = workspace(index)->workspaceMenus();
  for (int i = 0; i < menus.size(); ++i) {
    menuBar()->addAction(menus[i]->menuAction());
    if (i == 0) menuBar()->addMenu(workspace_menu_);
  }
  if (menus.isEmpty()) menuBar()->addMenu(workspace_menu_);
  setWindowTitle("metrack-studio — " + workspace(index)->workspaceTitle());
}

void ShellWindow::closeEvent(QCloseEvent* event) {
  // Each workspace decides (a recording asks first) and saves its layout;
  // the current one first: only it can be recording, and if it refuses,
  // nothing else has closed.
  std::vector<QMainWindow*> order = {windows_[static_cast<std::size_t>(currentIndex())]};
  for (QMainWindow* w : windows_)
    if (w != order.front()) order.push_back(w);
  for (QMainWindow* w : order)
    if (!w->close()) {
      event->ignore();
      return;
    }
  QSettings settings;
  settings.setValue("shell/geometry", saveGeometry());
  settings.setValue("shell/workspace", currentIndex());
  event->accept();
}

}  // namespace metrack::ui
