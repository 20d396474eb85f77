#pragma once
// Coil currents: one tile per coil (actuators as rows, coils x y z as
// columns) with the RMS current in mA, its nominal and deviation, the state
// from live::CoilMonitor, and a history plot with the nominal band (±10 %).
// A coil that is off band, open or silent turns its tile red and names the
// problem in the banner above the tiles.
#include <memory>
#include <vector>

#include <QLabel>
#include <QWidget>

#include "core/live/coil_monitor.h"
#include "ui/plots/plot_widget.h"
#include "ui/plots/series_buffer.h"

namespace metrack::ui {

class CoilPanel : public QWidget {
  Q_OBJECT
 public:
  explicit CoilPanel(const Rig& rig, QWidget* parent = nullptr);

  // After monitor.push(result): appends every coil's RMS to its history.
  void append(double time_s, const live::CoilMonitor& monitor);
  void refresh(const live::CoilMonitor& monitor);
  void clear();
  void setWindowSeconds(double seconds);

  bool alarmShown(int coil) const { return tiles_.at(static_cast<std::size_t>(coil)).alarm; }
  QString bannerText() const { return banner_->text(); }
  QString valueText(int coil) const { return tiles_.at(static_cast<std::size_t>(coil)).value->text(); }
  int coilCount() const { return static_cast<int>(tiles_.size()); }
  PlotWidget* plot(int coil) const { return tiles_.at(static_cast<std::size_t>(coil)).plot; }

 private:
  struct Tile {
    QWidget* box = nullptr;
    QLabel* value = nullptr;
    QLabel* detail = nullptr;
    PlotWidget* plot = nullptr;
    std::unique_ptr<SeriesBuffer> history;
    double marked_nominal_a = 0.0;  // nominal whose band is drawn
    bool alarm = false;
  };
  std::vector<Tile> tiles_;
  QLabel* banner_ = nullptr;
};

}  // namespace metrack::ui
