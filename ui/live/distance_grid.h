#pragma once
// The per-pair distance view: one tile per actuator-sensor pair (actuators as
// rows, sensors as columns, as the paper's Figure 5), each with the current
// value in cm and a scrolling plot of the estimate and, where the source has
// one, the reference. Fed from FrameResults by the window's timer; draws only
// on refresh().
#include <memory>
#include <vector>

#include <QLabel>
#include <QWidget>

#include "core/pipeline.h"
#include "ui/plots/plot_widget.h"
#include "ui/plots/series_buffer.h"

namespace metrack::ui {

class DistanceGrid : public QWidget {
  Q_OBJECT
 public:
  DistanceGrid(const Rig& rig, QWidget* parent = nullptr);

  // Appends one frame's estimates (and the reference distances, NaN if none).
  void append(const FrameResult& result, const std::vector<double>& reference_m);
  void refresh();
  void clear();
  void setWindowSeconds(double seconds);

  // What the tile shows, for tests: the newest estimate in metres (NaN = n/a).
  double shownDistanceM(int pair) const;
  int plottedPoints(int pair) const;
  int pairCount() const { return static_cast<int>(tiles_.size()); }

 private:
  struct Tile {
    QLabel* title = nullptr;
    QLabel* value = nullptr;
    PlotWidget* plot = nullptr;
    std::unique_ptr<SeriesBuffer> estimate, reference;
    double shown_m = 0.0;
  };
  std::vector<Tile> tiles_;
};

}  // namespace metrack::ui
