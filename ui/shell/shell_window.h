#pragma once
// metrack-studio's window: a mode bar on the left (Live, Characterize,
// Calibrate, Review), the current workspace in the middle, the shell's menus (File,
// Workspace, then the current workspace's own) at the top. The workspaces are QMainWindows
// embedded as widgets, so each keeps its docks, toolbar and status bar, and
// its own saved layout (QSettings, one key per workspace).
//
// Lifecycle: construct (every workspace built, the last one used shown) ->
// switchTo(i) [asks first when the current workspace records; stops it] ->
// close (each workspace's close: it may refuse, e.g. a recording the user
// keeps; saves the layouts).
#include <functional>
#include <vector>

#include <QActionGroup>
#include <QMainWindow>
#include <QStackedWidget>
#include <QToolBar>

#include "ui/shell/workspace.h"

namespace metrack::ui {

class LiveWorkspace;
class CharacterizeWorkspace;
class CalibrateWorkspace;
class ReviewWorkspace;

class ShellWindow : public QMainWindow {
  Q_OBJECT
 public:
  enum Index { kLive = 0, kCharacterize = 1, kCalibrate = 2, kReview = 3 };
  explicit ShellWindow(QWidget* parent = nullptr);
  ~ShellWindow() override;

  // False when the user kept the current workspace (it records).
  bool switchTo(int index);
  int currentIndex() const { return stack_->currentIndex(); }
  LiveWorkspace* live() const { return live_; }
  CharacterizeWorkspace* characterize() const { return characterize_; }
  CalibrateWorkspace* calibrate() const { return calibrate_; }
  ReviewWorkspace* review() const { return review_; }
  Workspace* workspace(int index) const;
  QToolBar* modeBar() const { return mode_bar_; }
  // Replaces the "stop the recording and switch?" question (tests).
  void setSwitchConfirmation(std::function<bool(const QString&)> f) { confirm_ = std::move(f); }

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  void showMenusOf(int index);

  LiveWorkspace* live_ = nullptr;
  CharacterizeWorkspace* characterize_ = nullptr;
  CalibrateWorkspace* calibrate_ = nullptr;
  ReviewWorkspace* review_ = nullptr;
  std::vector<QMainWindow*> windows_;
  QStackedWidget* stack_ = nullptr;
  QToolBar* mode_bar_ = nullptr;
  QActionGroup* modes_ = nullptr;
  QMenu* workspace_menu_ = nullptr;
  std::function<bool(const QString&)> confirm_;
};

}  // namespace metrack::ui
