#pragma once
// metrack-studio's main window: the simulated rig (default source) with its
// scenario and speed, Start/Stop, and the live per-pair distances. A 30 Hz
// timer advances the source by the wall time elapsed and redraws once per
// tick, never per frame.
#include <memory>

#include <QComboBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QMainWindow>
#include <QPushButton>
#include <QTimer>

#include "io/live_sim.h"
#include "ui/live/distance_grid.h"

namespace metrack::ui {

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  void start();
  void stop();
  bool running() const { return timer_.isActive(); }
  // Advances the source by `seconds` at once (tests; the timer does it live).
  void advance(double seconds);
  DistanceGrid* distanceGrid() const { return grid_; }
  io::LiveSimulation* source() const { return source_.get(); }
  // The engine's newest estimate per pair (what the tiles must show).
  const FrameResult& lastResult() const { return last_; }

 private:
  void rebuildSource();
  void tick();

  std::unique_ptr<io::LiveSimulation> source_;
  DistanceGrid* grid_ = nullptr;
  QComboBox* scenario_ = nullptr;
  QComboBox* window_ = nullptr;
  QPushButton* start_ = nullptr;
  QLabel* status_ = nullptr;
  QTimer timer_;
  QElapsedTimer clock_;
  FrameResult last_;
  long long frames_ = 0;
};

}  // namespace metrack::ui
