#include "ui/live/distance_grid.h"

#include <cmath>

#include <QGridLayout>
#include <QVBoxLayout>

namespace metrack::ui {

namespace {
// 60 s at 93.75 Hz: the longest window the view offers.
constexpr std::size_t kSeriesCapacity = 5625;
}

DistanceGrid::DistanceGrid(const Rig& rig, QWidget* parent) : QWidget(parent) {
  auto* grid = new QGridLayout(this);
  grid->setSpacing(8);
  const int sensors = static_cast<int>(rig.sensors.size());
  for (int a = 0; a < static_cast<int>(rig.actuators.size()); ++a) {
    for (int s = 0; s < sensors; ++s) {
      Tile t;
      auto* box = new QWidget(this);
      box->setObjectName("pairTile");
      box->setStyleSheet("#pairTile { background: palette(base); border: 1px solid palette(mid); border-radius: 4px; }");
      auto* v = new QVBoxLayout(box);
      v->setContentsMargins(6, 4, 6, 4);
      auto* head = new QHBoxLayout();
      t.title = new QLabel(QString::fromStdString(rig.pair_name(a, s)) + "  <span style='color:gray'>" +
                               QString::fromStdString(rig.actuators[a].placement) + " – " +
                               QString::fromStdString(rig.sensors[s].placement) + "</span>",
                           box);
      t.title->setTextFormat(Qt::RichText);
      t.value = new QLabel("—", box);
      QFont big = t.value->font();
      big.setPointSizeF(big.pointSizeF() * 1.6);
      big.setBold(true);
      t.value->setFont(big);
      t.value->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
      head->addWidget(t.title, 1);
      head->addWidget(t.value);
      v->addLayout(head);
      t.plot = new PlotWidget(box);
      t.plot->setYLabel("distance (cm)");
      t.plot->setYRange(0, 70);
      t.estimate = std::make_unique<SeriesBuffer>(kSeriesCapacity);
      t.reference = std::make_unique<SeriesBuffer>(kSeriesCapacity);
      t.plot->addCurve(t.estimate.get(), QColor(0, 90, 181), "estimate");
      t.plot->addCurve(t.reference.get(), QColor(120, 120, 120), "reference", true);
      t.plot->setMinimumHeight(150);
      v->addWidget(t.plot, 1);
      grid->addWidget(box, a, s);
      tiles_.push_back(std::move(t));
    }
  }
  setWindowSeconds(10.0);
}

void DistanceGrid::append(const FrameResult& r, const std::vector<double>& reference_m) {
  if (!r.window_full) return;
  for (std::size_t p = 0; p < tiles_.size() && p < r.pairs.size(); ++p) {
    const PairResult& pr = r.pairs[p];
    const double d = pr.valid ? pr.distance_m : std::nan("");
    tiles_[p].estimate->append(r.time_s, 100.0 * d);
    tiles_[p].reference->append(r.time_s, p < reference_m.size() ? 100.0 * reference_m[p] : std::nan(""));
    tiles_[p].shown_m = d;
  }
}

void DistanceGrid::refresh() {
  for (auto& t : tiles_) {
    t.value->setText(std::isfinite(t.shown_m) ? QString::number(100.0 * t.shown_m, 'f', 1) + " cm"
                                              : QStringLiteral("n/a"));
    t.plot->refresh();
  }
}

void DistanceGrid::clear() {
  for (auto& t : tiles_) {
    t.estimate->clear();
    t.reference->clear();
    t.shown_m = std::nan("");
  }
  refresh();
}

void DistanceGrid::setWindowSeconds(double seconds) {
  for (auto& t : tiles_) t.plot->setXWindow(seconds);
}

double DistanceGrid::shownDistanceM(int pair) const { return tiles_.at(pair).shown_m; }

int DistanceGrid::plottedPoints(int pair) const { return tiles_.at(pair).plot->pointCount(0); }

}  // namespace metrack::ui
