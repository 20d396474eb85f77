#pragma once
// Review's stride event editor (docs/user/review-and-export.md#stride-events-edited-by-hand-metrack-gait-events): the knee pair
// of each leg over the range, its stride events as vertical lines (left red, right blue), and
// the edits made by hand, kept beside the session (io/review/stride_edits.h), never in it.
//
//   - drag a line: move that event;  right-click a line: delete it;  double-click: add one
//   - Undo takes back the last edit not saved yet; Save writes them to the sidecar
//   - the lines are the detected events of the last gait run of the range with every edit
//     (saved, then unsaved) applied by core (gait::apply_stride_edits): what the Gait tab
//     uses when it runs next, so the tab is stale after every edit
//
// The editor draws and records; gait itself runs in the workspace (findEventsRequested).
// Edits are checked as `metrack gait-events` checks them: a delete or move takes the nearest
// event within gait::kStrideEditMatchS (stored at its exact time), an add or a move's target
// keeps that far from every other event and lies within the session.
#include <array>
#include <vector>

#include <QString>
#include <QWidget>

#include "io/jobs/gait.h"
#include "io/review/stride_edits.h"

class QLabel;
class QPushButton;

namespace metrack::io {
class SessionOverview;
}

namespace metrack::ui {

class PlotWidget;

class StrideEventEditor : public QWidget {
  Q_OBJECT
 public:
  explicit StrideEventEditor(QWidget* parent = nullptr);

  // A session opened (overview outlives the editor's use of it, until the next call) with
  // the edits kept beside it; `error` when they could not be read (editing is then off).
  void setSession(const QString& path, const io::SessionOverview* overview,
                  std::vector<io::StoredStrideEdit> saved, const QString& error);
  // The gait of a range, run with edits(): its knee pairs and detected events.
  void setGait(const io::GaitJobResult& result);

  // Saved, then unsaved, in the order made: what gait should apply.
  std::vector<io::StoredStrideEdit> edits() const;
  std::size_t unsavedCount() const { return pending_.size(); }
  // Changes with every edit and undo (the Gait tab compares it with its own).
  int revision() const { return revision_; }
  bool hasEvents() const { return has_gait_; }

  // What the mouse does, for scripts and tests too; false + message when refused.
  bool addEvent(gait::Leg leg, double t_s);
  bool deleteEvent(gait::Leg leg, double t_s);
  bool moveEvent(gait::Leg leg, double t_s, double to_s);
  bool undo();
  bool save();

  // The events drawn for a leg (detected, with every edit applied), ascending.
  std::vector<double> events(gait::Leg leg) const;
  PlotWidget* plot(gait::Leg leg) const { return plots_[static_cast<std::size_t>(gait::index(leg))]; }
  QString lastMessage() const { return message_; }

 signals:
  void editsChanged();
  void findEventsRequested();
  void messageChanged(const QString& text, bool error);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  bool apply(gait::Leg leg, gait::StrideEdit edit);
  void refresh();
  void say(const QString& text, bool error);
  // The event of `leg` drawn within a few pixels of canvas x, or NaN.
  double eventNear(gait::Leg leg, double pixel_x) const;

  QString path_;
  const io::SessionOverview* overview_ = nullptr;
  double session_start_s_ = 0.0, session_end_s_ = 0.0;
  bool editable_ = false;
  std::vector<io::StoredStrideEdit> saved_, pending_;
  int revision_ = 0;
  bool has_gait_ = false;
  double from_s_ = 0.0, to_s_ = 0.0;
  std::array<std::vector<double>, 2> detected_;
  std::array<QString, 2> knee_pair_;
  std::array<std::vector<double>, 2> time_s_, distance_cm_;
  std::array<PlotWidget*, 2> plots_{};
  std::array<const QObject*, 2> canvases_{};  // the plots' canvases, whose events are filtered
  QLabel* status_ = nullptr;
  QPushButton* find_button_ = nullptr;
  QPushButton* undo_button_ = nullptr;
  QPushButton* save_button_ = nullptr;
  // A drag in progress: the leg, the event's time and where it is now.
  int drag_leg_ = -1;
  double drag_from_s_ = 0.0, drag_to_s_ = 0.0;
  QString message_;
};

}  // namespace metrack::ui
