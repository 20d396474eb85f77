#pragma once
// The per-pair distance view: one tile per actuator-sensor pair (actuators as
// rows, sensors as columns, as the paper's Figure 5), each with the current
// value in cm and a scrolling plot of the estimate and, where the source has
// one, the reference (dashed). A bar above the tiles picks the time window
// (5-60 s) and pauses the display (acquisition goes on; while paused the
// plots zoom and drag with the mouse, double-click resets). Fed from
// FrameResults by the window's timer; draws only on refresh().
#include <limits>
#include <memory>
#include <vector>

#include <QComboBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QPushButton>
#include <QWidget>

#include "core/pipeline.h"
#include "ui/plots/plot_widget.h"
#include "ui/plots/series_buffer.h"

namespace metrack::ui {

class DistanceGrid : public QWidget {
  Q_OBJECT
 public:
  explicit DistanceGrid(const Rig& rig, QWidget* parent = nullptr);

  // Appends one frame's estimates (and the reference distances, NaN if none; ignored
  // while the reference comes from elsewhere, see setExternalReference).
  void append(const FrameResult& result, const std::vector<double>& reference_m);
  // The reference from an LSL motion-capture stream (io/jobs/lsl_reference.h): it arrives
  // after its frames, so it is appended on its own, with the estimate's error, which the
  // tile shows beside the reference ("ref 23.4 · err +0.4 cm").
  void setExternalReference(bool on) { external_reference_ = on; }
  void appendReference(double time_s, const std::vector<double>& reference_m,
                       const std::vector<double>& error_m);
  // The newest error shown (metres, NaN = none), for tests.
  double shownErrorM(int pair) const { return tiles_.at(static_cast<std::size_t>(pair)).error_m; }
  // Redraws the values and, unless paused, the plots: these only once their
  // traces have moved by a pixel, or 100 ms have passed (see plotsDue).
  void refresh();
  void clear();
  void setWindowSeconds(double seconds);
  double windowSeconds() const;
  void setPaused(bool paused);
  bool paused() const { return paused_; }
  // A vertical line with a label on every plot (an event marker).
  void addEventMarker(double time_s, const QString& label);

  // What the tile shows, for tests: the newest estimate in metres (NaN = n/a),
  // and the value label's text.
  double shownDistanceM(int pair) const;
  QString shownText(int pair) const;
  // Whether the value label is wide enough for the text it shows (in its font).
  bool shownTextFits(int pair) const;
  int plottedPoints(int pair) const;
  int pairCount() const { return static_cast<int>(tiles_.size()); }
  PlotWidget* plot(int pair) const { return tiles_.at(static_cast<std::size_t>(pair)).plot; }

 private:
  struct Tile {
    QLabel* title = nullptr;
    QLabel* value = nullptr;
    QLabel* reference_value = nullptr;
    PlotWidget* plot = nullptr;
    std::unique_ptr<SeriesBuffer> estimate, reference;
    double shown_m = 0.0, reference_m = 0.0, error_m = 0.0;
    InvalidReason reason = InvalidReason::kWindowFilling;
  };
  bool plotsDue();

  std::vector<Tile> tiles_;
  QComboBox* window_ = nullptr;
  QPushButton* pause_ = nullptr;
  bool paused_ = false;
  bool external_reference_ = false;
  double drawn_until_s_ = std::numeric_limits<double>::quiet_NaN();  // newest time last drawn
  QElapsedTimer since_drawn_;
};

}  // namespace metrack::ui
