#include "ui/main_window.h"

#include <QHBoxLayout>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>

#include "core/sim/hardware.h"

namespace metrack::ui {

namespace {
constexpr int kRedrawIntervalMs = 33;  // about 30 redraws a second
constexpr double kMaxCatchUpS = 0.25;  // after a stall, skip rather than flood
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("metrack-studio — simulated rig");
  auto* bar = addToolBar("Source");
  bar->setMovable(false);
  bar->addWidget(new QLabel(" Source: simulated rig  ", this));
  scenario_ = new QComboBox(this);
  scenario_->addItem("Treadmill gait, 1.0 m/s", 1.0);
  scenario_->addItem("Treadmill gait, 0.5 m/s", 0.5);
  scenario_->addItem("Wand around A0-S0", -1.0);
  scenario_->addItem("Static", 0.0);
  bar->addWidget(scenario_);
  bar->addSeparator();
  start_ = new QPushButton("Stop", this);
  bar->addWidget(start_);
  bar->addSeparator();
  bar->addWidget(new QLabel(" Window: ", this));
  window_ = new QComboBox(this);
  for (int s : {5, 10, 20, 60}) window_->addItem(QString("%1 s").arg(s), s);
  window_->setCurrentIndex(1);
  bar->addWidget(window_);

  status_ = new QLabel(this);
  statusBar()->addPermanentWidget(status_);

  rebuildSource();
  connect(&timer_, &QTimer::timeout, this, &MainWindow::tick);
  connect(start_, &QPushButton::clicked, this, [this] { running() ? stop() : start(); });
  connect(scenario_, &QComboBox::currentIndexChanged, this, [this] {
    const bool was = running();
    stop();
    rebuildSource();
    if (was) start();
  });
  connect(window_, &QComboBox::currentIndexChanged, this,
          [this] { grid_->setWindowSeconds(window_->currentData().toDouble()); });
  resize(1600, 1000);
}

MainWindow::~MainWindow() = default;

void MainWindow::rebuildSource() {
  sim::SimulationConfig c;
  const double v = scenario_->currentData().toDouble();
  c.motion.scenario = v > 0 ? sim::Scenario::kGait : v < 0 ? sim::Scenario::kWand : sim::Scenario::kStatic;
  c.motion.speed_m_per_s = v > 0 ? v : 1.0;
  source_ = std::make_unique<io::LiveSimulation>(c);
  last_ = FrameResult{};
  frames_ = 0;
  if (!grid_) {
    grid_ = new DistanceGrid(source_->rig(), this);
    setCentralWidget(grid_);
  }
  grid_->clear();
}

void MainWindow::start() {
  clock_.start();
  timer_.start(kRedrawIntervalMs);
  start_->setText("Stop");
}

void MainWindow::stop() {
  timer_.stop();
  start_->setText("Start");
}

void MainWindow::advance(double seconds) {
  std::vector<double> reference(static_cast<std::size_t>(source_->rig().pair_count()));
  source_->advance(seconds, [&](const FrameResult& r) {
    for (std::size_t p = 0; p < reference.size(); ++p)
      reference[p] = source_->reference_distance_m(static_cast<int>(p), r.time_s);
    grid_->append(r, reference);
    last_ = r;
    ++frames_;
  });
  grid_->refresh();
  status_->setText(QString("simulated %1 s · %2 frames · %3 Hz frame rate")
                       .arg(source_->time_s(), 0, 'f', 1)
                       .arg(frames_)
                       .arg(source_->rig().sample_rate_hz / source_->rig().frame_size, 0, 'f', 2));
}

void MainWindow::tick() {
  const double elapsed = std::min(clock_.restart() / 1000.0, kMaxCatchUpS);
  advance(elapsed);
}

}  // namespace metrack::ui
