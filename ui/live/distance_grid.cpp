#include "ui/live/distance_grid.h"

#include <algorithm>
#include <cmath>

#include <QGridLayout>
#include <QHBoxLayout>
#include <QVBoxLayout>

#include "ui/widgets/elided_label.h"
#include "ui/widgets/fixed_size.h"
#include "ui/widgets/tile_grid.h"

namespace metrack::ui {

namespace {
// 60 s at 93.75 Hz: the longest window the view offers.
constexpr std::size_t kSeriesCapacity = 5625;
constexpr double kYMaxCm = 70.0;  // the gait and wand scenarios span 10-60 cm
const QColor kEstimateColor(0, 90, 181);
const QColor kReferenceColor(
    213, 94, 0);  // vermillion: tells apart from the blue estimate where they overlap
const QColor kEventColor(200, 110, 0);
// A distance as the tiles show it: cm with one decimal up to 9999.9 cm (valid
// estimates end at 10 m, core/plausible_range.h; a reference may lie beyond),
// metres past that. The labels are sized for the widest ("0000.0 cm"), so no
// digit is cut off.
QString distance_text(double m) {
  const double cm = 100.0 * m;
  if (std::abs(cm) < 9999.95) return QString::number(cm, 'f', 1) + " cm";
  return QString::number(m, 'f', 1) + " m";
}
constexpr const char* kWidestDistance = "-0000.0 cm";
}  // namespace

DistanceGrid::DistanceGrid(const Rig& rig, QWidget* parent) : QWidget(parent) {
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(4, 4, 4, 4);
  auto* bar = new QHBoxLayout();
  bar->addWidget(new QLabel("Window:", this));
  window_ = new QComboBox(this);
  window_->setObjectName("distanceWindow");
  for (int s : {5, 10, 20, 30, 60}) window_->addItem(QString("%1 s").arg(s), s);
  bar->addWidget(window_);
  pause_ = new QPushButton("Pause", this);
  pause_->setObjectName("distancePause");
  pause_->setCheckable(true);
  pause_->setToolTip(
      "Freeze the plots (acquisition and recording go on). "
      "While paused: mouse wheel zooms, drag pans, double-click resets.");
  bar->addWidget(pause_);
  // The curves' key; how to zoom is its tooltip (the bar fits 1024 px screens).
  auto* legend = new QLabel(
      "<span style='color:#005ab5'>━ estimate</span>&nbsp;&nbsp;"
      "<span style='color:#d55e00'>╌ reference</span>",
      this);
  legend->setTextFormat(Qt::RichText);
  legend->setToolTip("Mouse wheel: zoom the y axis · double-click: reset");
  bar->addSpacing(12);
  bar->addWidget(legend);
  bar->addStretch(1);
  outer->addLayout(bar);

  const int sensors = static_cast<int>(rig.sensors.size());
  // Sensors as columns where they fit (the paper's Figure 5), fewer columns
  // and a scroll bar on small screens (ui/widgets/tile_grid.h).
  auto* grid = new TileGrid(sensors, this);
  grid->setObjectName("distanceTiles");
  outer->addWidget(grid, 1);
  // What a tile's second value can show: the reference, or why there is no
  // estimate.
  QStringList reference_texts{QString("ref ") + kWidestDistance, "ref -000.0 · err -00.0 cm"};
  for (int code = 0; code < 256; ++code) {
    const QString name = QString::fromUtf8(to_string(static_cast<InvalidReason>(code)));
    if (name == "?") break;
    reference_texts << name;
  }
  for (int a = 0; a < static_cast<int>(rig.actuators.size()); ++a) {
    for (int s = 0; s < sensors; ++s) {
      Tile t;
      auto* box = new QWidget(grid->content());
      box->setObjectName("pairTile");
      box->setStyleSheet(
          "#pairTile { background: palette(base); border: 1px solid palette(mid); border-radius: "
          "4px; }");
      auto* v = new QVBoxLayout(box);
      v->setContentsMargins(6, 4, 6, 4);
      v->setSpacing(2);
      // Row 1: pair name and the current value; row 2: placements and the reference.
      auto* head = new QGridLayout();
      head->setHorizontalSpacing(6);
      head->setVerticalSpacing(0);
      t.title = new QLabel("<b>" + QString::fromStdString(rig.pair_name(a, s)) + "</b>", box);
      t.title->setTextFormat(Qt::RichText);
      auto* where = new ElidedLabel(QString::fromStdString(rig.actuators[a].placement) + " – " +
                                        QString::fromStdString(rig.sensors[s].placement),
                                    box);
      where->setStyleSheet("color: gray");
      t.value = new QLabel("—", box);
      QFont big = t.value->font();
      big.setPointSizeF(big.pointSizeF() * 1.6);
      big.setBold(true);
      t.value->setFont(big);
      t.value->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
      fix_label_size(t.value, {kWidestDistance, "n/a"});
      t.reference_value = new QLabel(box);
      t.reference_value->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
      t.reference_value->setStyleSheet("color: gray");
      fix_label_size(t.reference_value, reference_texts);
      head->addWidget(t.title, 0, 0, Qt::AlignLeft | Qt::AlignVCenter);
      head->addWidget(t.value, 0, 1);
      head->addWidget(where, 1, 0);
      head->addWidget(t.reference_value, 1, 1);
      head->setColumnStretch(0, 1);
      v->addLayout(head);
      t.plot = new PlotWidget(box);
      t.plot->setYLabel("distance (cm)");
      t.plot->setYRange(0, kYMaxCm);
      t.plot->setInteractive(true);
      t.estimate = std::make_unique<SeriesBuffer>(kSeriesCapacity);
      t.reference = std::make_unique<SeriesBuffer>(kSeriesCapacity);
      t.plot->addCurve(t.estimate.get(), kEstimateColor, "estimate");
      t.plot->addCurve(t.reference.get(), kReferenceColor, "reference", true);
      v->addWidget(t.plot, 1);
      grid->addTile(box);
      tiles_.push_back(std::move(t));
    }
  }
  connect(window_, &QComboBox::currentIndexChanged, this, [this] {
    setWindowSeconds(window_->currentData().toDouble());
    refresh();
  });
  connect(pause_, &QPushButton::toggled, this, [this](bool on) { setPaused(on); });
  window_->setCurrentIndex(1);
  setWindowSeconds(10.0);
  clear();
}

void DistanceGrid::append(const FrameResult& r, const std::vector<double>& reference_m) {
  if (!r.window_full) return;
  for (std::size_t p = 0; p < tiles_.size() && p < r.pairs.size(); ++p) {
    const PairResult& pr = r.pairs[p];
    const double d = pr.valid ? pr.distance_m : std::nan("");
    const double ref = p < reference_m.size() ? reference_m[p] : std::nan("");
    Tile& t = tiles_[p];
    t.estimate->append(r.time_s, 100.0 * d);
    t.shown_m = d;
    t.reason = pr.reason;
    if (external_reference_) continue;
    t.reference->append(r.time_s, 100.0 * ref);
    t.reference_m = ref;
    t.error_m = std::nan("");
  }
}

void DistanceGrid::appendReference(double time_s, const std::vector<double>& reference_m,
                                   const std::vector<double>& error_m) {
  for (std::size_t p = 0; p < tiles_.size() && p < reference_m.size(); ++p) {
    Tile& t = tiles_[p];
    t.reference->append(time_s, 100.0 * reference_m[p]);
    t.reference_m = reference_m[p];
    t.error_m = p < error_m.size() ? error_m[p] : std::nan("");
  }
}

void DistanceGrid::refresh() {
  for (auto& t : tiles_) {
    if (std::isfinite(t.shown_m)) {
      t.value->setText(distance_text(t.shown_m));
      t.value->setToolTip({});
    } else {
      t.value->setText(t.reason == InvalidReason::kWindowFilling ? QStringLiteral("—")
                                                                 : QStringLiteral("n/a"));
      t.value->setToolTip(QString("no estimate: %1").arg(to_string(t.reason)));
    }
    const bool with_error = std::isfinite(t.error_m) && std::isfinite(t.reference_m) &&
                            std::abs(t.reference_m) < 9.9995 && std::abs(t.error_m) < 0.9995;
    t.reference_value->setText(
        with_error ? QString("ref %1 · err %2 cm")
                         .arg(100.0 * t.reference_m, 0, 'f', 1)
                         .arg(QString::asprintf("%+.1f", 100.0 * t.error_m))
        : std::isfinite(t.reference_m)
            ? "ref " + distance_text(t.reference_m)
            : (std::isfinite(t.shown_m) || t.reason == InvalidReason::kWindowFilling
                   ? QString()
                   : QString::fromUtf8(to_string(t.reason))));
  }
  if (!paused_ && plotsDue())
    for (auto& t : tiles_) t.plot->refresh();
}

// A strip chart scrolls by width / window pixels a second: at the default
// 10 s on a ~140 px plot, a pixel every ~70 ms. Redrawing it at every 33 ms
// tick moved the traces by a fraction of a pixel, at ~60 % of the GUI
// thread's time. The plots are drawn once the newest frame lies a pixel
// further, and at least every 100 ms, so the newest estimate never waits
// longer than that; the values above them change at every tick.
bool DistanceGrid::plotsDue() {
  double newest = -std::numeric_limits<double>::infinity();
  for (const auto& t : tiles_)
    if (!t.estimate->empty()) newest = std::max(newest, t.estimate->last_time());
  const double px_per_s = std::max(1, tiles_.empty() ? 1 : tiles_.front().plot->width()) /
                          std::max(windowSeconds(), 1e-3);
  const bool due = !since_drawn_.isValid() || !std::isfinite(drawn_until_s_) ||
                   !(newest >= drawn_until_s_) ||  // a restart, a replay's seek
                   (newest - drawn_until_s_) * px_per_s >= 1.0 || since_drawn_.elapsed() >= 100;
  if (due) {
    drawn_until_s_ = newest;
    since_drawn_.start();
  }
  return due;
}

void DistanceGrid::clear() {
  for (auto& t : tiles_) {
    t.estimate->clear();
    t.reference->clear();
    t.shown_m = t.reference_m = t.error_m = std::nan("");
    t.reason = InvalidReason::kWindowFilling;
    t.plot->clearMarkers();
    t.plot->refresh();
  }
  refresh();
}

void DistanceGrid::setWindowSeconds(double seconds) {
  const int i = window_->findData(static_cast<int>(std::lround(seconds)));
  if (i >= 0 && i != window_->currentIndex()) window_->setCurrentIndex(i);
  for (auto& t : tiles_) t.plot->setXWindow(seconds);
  drawn_until_s_ = std::numeric_limits<double>::quiet_NaN();  // draw at the next refresh
}

double DistanceGrid::windowSeconds() const {
  return window_->currentData().toDouble();
}

void DistanceGrid::setPaused(bool paused) {
  paused_ = paused;
  if (pause_->isChecked() != paused) pause_->setChecked(paused);
  pause_->setText(paused ? "Resume" : "Pause");
  for (auto& t : tiles_) {
    t.plot->setFrozen(paused);
    if (paused)
      t.plot->refresh();  // hands the plot all 60 s kept, so the user can pan back
    else
      t.plot->resetView();
  }
  if (!paused) refresh();
}

void DistanceGrid::addEventMarker(double time_s, const QString& label) {
  for (auto& t : tiles_) t.plot->addVerticalMarker(time_s, kEventColor, label, Qt::SolidLine);
  drawn_until_s_ = std::numeric_limits<double>::quiet_NaN();  // draw at the next refresh
}

double DistanceGrid::shownDistanceM(int pair) const {
  return tiles_.at(pair).shown_m;
}

QString DistanceGrid::shownText(int pair) const {
  return tiles_.at(pair).value->text();
}

bool DistanceGrid::shownTextFits(int pair) const {
  const QLabel* label = tiles_.at(pair).value;
  const QMargins m = label->contentsMargins();
  return label->fontMetrics().horizontalAdvance(label->text()) <=
         label->width() - m.left() - m.right() - 2 * label->margin();
}

int DistanceGrid::plottedPoints(int pair) const {
  return tiles_.at(pair).plot->pointCount(0);
}

}  // namespace metrack::ui
