#include "ui/review/stride_event_editor.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPushButton>
#include <QShortcut>
#include <QVBoxLayout>

#include "core/error.h"
#include "core/gait/stride_edits.h"
#include "io/review/session_overview.h"
#include "ui/plots/plot_widget.h"
#include "ui/review/review_colors.h"

namespace metrack::ui {

namespace {

using gait::Leg;
using K = gait::StrideEditKind;
constexpr double kGrabPixels = 6.0;  // how close to a line a press takes it

QColor leg_color(Leg leg) {
  return leg == Leg::kLeft ? review_colors::kLeftLeg : review_colors::kRightLeg;
}

std::size_t at(Leg leg) {
  return static_cast<std::size_t>(gait::index(leg));
}

}  // namespace

StrideEventEditor::StrideEventEditor(QWidget* parent) : QWidget(parent) {
  setObjectName("strideEventEditor");
  auto* v = new QVBoxLayout(this);
  auto* bar = new QHBoxLayout;
  find_button_ = new QPushButton("Find events");
  find_button_->setObjectName("strideFindButton");
  find_button_->setToolTip("Run the gait analysis of the range and draw its stride events");
  undo_button_ = new QPushButton("Undo");
  undo_button_->setObjectName("strideUndoButton");
  undo_button_->setToolTip("Take back the last edit not saved yet (Ctrl+Z)");
  save_button_ = new QPushButton("Save edits");
  save_button_->setObjectName("strideSaveButton");
  save_button_->setToolTip(
      "Keep the edits beside the session (SESSION.h5.stride-edits.json); the session itself is "
      "never written. Every gait result and export uses them");
  status_ = new QLabel;
  status_->setObjectName("strideStatus");
  status_->setWordWrap(true);
  bar->addWidget(find_button_);
  bar->addWidget(undo_button_);
  bar->addWidget(save_button_);
  bar->addWidget(status_, 1);
  v->addLayout(bar);
  auto* hint = new QLabel(
      "Drag a line to move that stride event, right-click a line to delete it, double-click to "
      "add one. Solid: as detected; dashed: edited by hand; grey dash-dotted: deleted.");
  hint->setWordWrap(true);
  v->addWidget(hint);
  for (Leg leg : gait::kLegs) {
    auto* plot = new PlotWidget;
    plot->setObjectName(QString("strideEvents") + (leg == Leg::kLeft ? "Left" : "Right"));
    plot->addStaticCurve(leg_color(leg), QString(gait::to_string(leg)) + " knee pair");
    plot->setYAuto(true, 0.02 * review_colors::kCmPerM);
    plot->setYTickCount(4);
    plot->setYLabel("cm");
    plot->setLegendVisible(true);
    plot->setMinimumHeight(140);
    canvases_[at(leg)] = plot->canvas();
    plot->canvas()->installEventFilter(this);
    plot->canvas()->setMouseTracking(false);
    plots_[at(leg)] = plot;
    v->addWidget(plot, 1);
  }
  connect(find_button_, &QPushButton::clicked, this, &StrideEventEditor::findEventsRequested);
  connect(undo_button_, &QPushButton::clicked, this, &StrideEventEditor::undo);
  connect(save_button_, &QPushButton::clicked, this, &StrideEventEditor::save);
  auto* undo_key = new QShortcut(QKeySequence::Undo, this);
  undo_key->setContext(Qt::WidgetWithChildrenShortcut);
  connect(undo_key, &QShortcut::activated, this, &StrideEventEditor::undo);
  refresh();
}

void StrideEventEditor::setSession(const QString& path, const io::SessionOverview* overview,
                                   std::vector<io::StoredStrideEdit> saved,
                                   const QString& error) {
  path_ = path;
  overview_ = overview;
  saved_ = std::move(saved);
  pending_.clear();
  has_gait_ = false;
  editable_ = overview != nullptr && error.isEmpty();
  session_start_s_ = overview ? overview->first_time_s() : 0.0;
  session_end_s_ = overview ? overview->first_time_s() + overview->duration_s() : 0.0;
  ++revision_;
  message_.clear();
  if (!error.isEmpty()) say("Stride event edits cannot be read: " + error, true);
  refresh();
}

void StrideEventEditor::setGait(const io::GaitJobResult& r) {
  if (!overview_) return;
  has_gait_ = true;
  from_s_ = r.from_s;
  to_s_ = r.to_s;
  const std::int64_t a = overview_->frame_at(r.from_s), b = overview_->frame_at(r.to_s);
  const io::SessionWindow w = overview_->reader().read_frames(a, b - a + 1);
  for (Leg leg : gait::kLegs) {
    const std::size_t l = at(leg);
    detected_[l] = r.report.leg(leg).detected_event_times_s;
    knee_pair_[l] = QString::fromStdString(r.knee_pairs.names[l]);
    const auto k = static_cast<std::size_t>(r.knee_pairs.indices[l]);
    time_s_[l] = w.time_s;
    distance_cm_[l] = k < w.distance_m.size() ? w.distance_m[k] : std::vector<double>{};
    for (double& d : distance_cm_[l]) d *= review_colors::kCmPerM;
    plots_[l]->setCurveName(0, QString("%1 knee pair %2").arg(gait::to_string(leg), knee_pair_[l]));
  }
  refresh();
}

std::vector<io::StoredStrideEdit> StrideEventEditor::edits() const {
  std::vector<io::StoredStrideEdit> all = saved_;
  all.insert(all.end(), pending_.begin(), pending_.end());
  return all;
}

std::vector<double> StrideEventEditor::events(Leg leg) const {
  if (!has_gait_) return {};
  const auto by_leg = io::stride_edits_by_leg(edits());
  return gait::apply_stride_edits(detected_[at(leg)], by_leg[at(leg)], from_s_, to_s_,
                                  gait::to_string(leg))
      .time_s;
}

bool StrideEventEditor::apply(Leg leg, gait::StrideEdit e) {
  if (!editable_ || !has_gait_) {
    say(editable_ ? "Find the stride events of the range first." : "No session to edit.", true);
    return false;
  }
  const std::vector<double> now = events(leg);
  try {
    gait::check_stride_edit(e, session_start_s_, session_end_s_);
    if (e.kind != K::kAdd) {
      // The nearest event within the tolerance, at its exact time (as the CLI stores it).
      double best = std::nan("");
      for (double t : now)
        if (std::abs(t - e.time_s) <= gait::kStrideEditMatchS &&
            (std::isnan(best) || std::abs(t - e.time_s) < std::abs(best - e.time_s)))
          best = t;
      if (std::isnan(best))
        throw Error(QString("no %1 stride event within %2 s of %3 s")
                        .arg(gait::to_string(leg))
                        .arg(gait::kStrideEditMatchS)
                        .arg(e.time_s, 0, 'f', 3)
                        .toStdString());
      e.time_s = best;
    }
    const gait::EditedEvents check =
        gait::apply_stride_edits(now, std::span(&e, 1), from_s_, to_s_, gait::to_string(leg));
    if (!check.not_applied.empty()) throw Error(check.not_applied.front());
  } catch (const Error& err) {
    say(QString("Stride event not edited: ") + err.what(), true);
    return false;
  }
  io::StoredStrideEdit stored;
  stored.leg = leg;
  stored.edit = e;
  const char* user = std::getenv("USER");
  stored.author = user ? user : "";
  pending_.push_back(stored);
  ++revision_;
  say(QString("%1 %2 event at %3 s%4 (not saved yet)")
          .arg(QString(e.kind == K::kAdd      ? "Added"
                       : e.kind == K::kDelete ? "Deleted"
                                              : "Moved"),
               QString(gait::to_string(leg)))
          .arg(e.time_s, 0, 'f', 3)
          .arg(e.kind == K::kMove ? QString(" to %1 s").arg(e.to_s, 0, 'f', 3) : QString()),
      false);
  refresh();
  emit editsChanged();
  return true;
}

bool StrideEventEditor::addEvent(Leg leg, double t_s) {
  return apply(leg, {K::kAdd, t_s, 0.0});
}

bool StrideEventEditor::deleteEvent(Leg leg, double t_s) {
  return apply(leg, {K::kDelete, t_s, 0.0});
}

bool StrideEventEditor::moveEvent(Leg leg, double t_s, double to_s) {
  return apply(leg, {K::kMove, t_s, to_s});
}

bool StrideEventEditor::undo() {
  if (pending_.empty()) {
    say(saved_.empty() ? "Nothing to undo." : "Nothing unsaved to undo (metrack gait-events undo "
                                              "takes back saved edits).",
        false);
    return false;
  }
  pending_.pop_back();
  ++revision_;
  say("Undone.", false);
  refresh();
  emit editsChanged();
  return true;
}

bool StrideEventEditor::save() {
  if (!overview_ || pending_.empty()) return pending_.empty();
  try {
    const auto stored =
        io::append_stride_edits(path_.toStdString(), overview_->reader().created_utc(), pending_,
                                session_start_s_, session_end_s_);
    saved_.insert(saved_.end(), stored.begin(), stored.end());
    pending_.clear();
  } catch (const Error& e) {
    say(QString("Stride event edits not saved: ") + e.what(), true);
    return false;
  }
  ++revision_;
  say(QString("Saved: %1 stride event edits in %2")
          .arg(saved_.size())
          .arg(QString::fromStdString(io::stride_edits_path(path_.toStdString()))),
      false);
  refresh();
  emit editsChanged();
  return true;
}

void StrideEventEditor::say(const QString& text, bool error) {
  message_ = text;
  emit messageChanged(text, error);
}

void StrideEventEditor::refresh() {
  undo_button_->setEnabled(!pending_.empty());
  save_button_->setEnabled(!pending_.empty());
  find_button_->setEnabled(overview_ != nullptr);
  QString state = QString("%1 saved, %2 unsaved edits").arg(saved_.size()).arg(pending_.size());
  if (!pending_.empty()) state += " (exports use the saved ones)";
  if (!has_gait_) state = "Press Find events to draw the range's stride events. " + state;
  status_->setText(state + (message_.isEmpty() ? QString() : ". " + message_));
  for (Leg leg : gait::kLegs) {
    const std::size_t l = at(leg);
    PlotWidget* plot = plots_[l];
    plot->clearMarkers();
    if (!has_gait_) {
      plot->setCurveData(0, {}, {});
      plot->refresh();
      continue;
    }
    plot->setCurveData(0, time_s_[l], distance_cm_[l]);
    plot->setXRange(from_s_, to_s_ > from_s_ ? to_s_ : from_s_ + 1e-3);
    const std::vector<double> shown = events(leg);
    const auto is_detected = [&](double t) {
      return std::find(detected_[l].begin(), detected_[l].end(), t) != detected_[l].end();
    };
    for (double t : detected_[l])
      if (std::find(shown.begin(), shown.end(), t) == shown.end())
        plot->addVerticalMarker(t, QColor(110, 110, 110), {}, Qt::DashDotDotLine);
    for (double t : shown) {
      const bool dragged = static_cast<int>(l) == drag_leg_ && t == drag_from_s_;
      plot->addVerticalMarker(dragged ? drag_to_s_ : t, leg_color(leg), {},
                              is_detected(t) && !dragged ? Qt::SolidLine : Qt::DashLine);
    }
    plot->refresh();
    plot->replotMarkers();
  }
}

double StrideEventEditor::eventNear(Leg leg, double pixel_x) const {
  double best = std::nan(""), best_px = kGrabPixels;
  for (double t : events(leg)) {
    const double d = std::abs(plots_[at(leg)]->pixelAtX(t) - pixel_x);
    if (d <= best_px) best = t, best_px = d;
  }
  return best;
}

bool StrideEventEditor::eventFilter(QObject* watched, QEvent* event) {
  // Compared, never dereferenced: the filter sees the canvases' events while the plots are
  // still being made or already being destroyed.
  int l = -1;
  for (Leg leg : gait::kLegs)
    if (watched == canvases_[at(leg)]) l = gait::index(leg);
  const auto type = event->type();
  if (l < 0 || !(type == QEvent::MouseButtonPress || type == QEvent::MouseMove ||
                 type == QEvent::MouseButtonRelease || type == QEvent::MouseButtonDblClick))
    return QWidget::eventFilter(watched, event);
  const Leg leg = l == 0 ? Leg::kLeft : Leg::kRight;
  const auto* m = static_cast<QMouseEvent*>(event);
  const double px = m->position().x();
  PlotWidget* plot = plots_[static_cast<std::size_t>(l)];
  if (type == QEvent::MouseButtonDblClick && m->button() == Qt::LeftButton) {
    if (std::isnan(eventNear(leg, px))) addEvent(leg, plot->xAtPixel(px));
    return true;  // not the plot's reset-view
  }
  if (type == QEvent::MouseButtonPress) {
    const double t = eventNear(leg, px);
    if (std::isnan(t)) return true;
    if (m->button() == Qt::RightButton) {
      deleteEvent(leg, t);
    } else if (m->button() == Qt::LeftButton) {
      drag_leg_ = l;
      drag_from_s_ = drag_to_s_ = t;
    }
    return true;
  }
  if (type == QEvent::MouseMove && drag_leg_ == l) {
    drag_to_s_ = plot->xAtPixel(px);
    refresh();
    return true;
  }
  if (type == QEvent::MouseButtonRelease && drag_leg_ == l) {
    const double from = drag_from_s_, to = plot->xAtPixel(px);
    drag_leg_ = -1;
    // Less than two pixels is a click, not a move.
    if (std::abs(plot->pixelAtX(to) - plot->pixelAtX(from)) >= 2.0)
      moveEvent(leg, from, to);
    else
      refresh();
    return true;
  }
  return true;  // the plot's own drag and zoom stay off while editing
}

}  // namespace metrack::ui
