#include "ui/live/coil_panel.h"

#include <algorithm>
#include <cmath>

#include <QGridLayout>
#include <QVBoxLayout>

#include "ui/widgets/elided_label.h"
#include "ui/widgets/tile_grid.h"
#include "ui/plots/on_screen.h"

namespace metrack::ui {

namespace {
constexpr std::size_t kHistoryCapacity = 5625;  // 60 s at 93.75 Hz
const QColor kCurrentColor(0, 114, 178);
const QColor kBandColor(0, 150, 80);
const QColor kAlarmColor(200, 30, 30);
const char* kTileStyle = "#coilTile { background: palette(base); border: 1px solid palette(mid); border-radius: 4px; }";
const char* kAlarmTileStyle = "#coilTile { background: #fde8e8; border: 2px solid #c81e1e; border-radius: 4px; }";
}  // namespace

CoilPanel::CoilPanel(const Rig& rig, QWidget* parent) : QWidget(parent) {
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(4, 4, 4, 4);
  banner_ = new QLabel(this);
  banner_->setObjectName("coilBanner");
  banner_->setWordWrap(true);
  outer->addWidget(banner_);
  // An actuator's coils as a row where they fit, fewer columns and a scroll
  // bar on small screens (ui/widgets/tile_grid.h).
  std::size_t coils_per_actuator = 1;
  for (const auto& actuator : rig.actuators)
    coils_per_actuator = std::max(coils_per_actuator, actuator.coils.size());
  auto* grid = new TileGrid(static_cast<int>(coils_per_actuator), this);
  grid->setObjectName("coilTiles");
  outer->addWidget(grid, 1);
  for (int a = 0; a < static_cast<int>(rig.actuators.size()); ++a) {
    for (int j = 0; j < static_cast<int>(rig.actuators[a].coils.size()); ++j) {
      const Coil& c = rig.actuators[a].coils[j];
      Tile t;
      t.box = new QWidget(grid->content());
      t.box->setObjectName("coilTile");
      t.box->setStyleSheet(kTileStyle);
      auto* v = new QVBoxLayout(t.box);
      v->setContentsMargins(6, 4, 6, 4);
      v->setSpacing(2);
      auto* head = new QHBoxLayout();
      auto* title = new QLabel(QString("<b>%1.%2</b>").arg(QString::fromStdString(rig.actuators[a].name)).arg(QChar(c.axis)),
                               t.box);
      auto* info = new ElidedLabel(QString("%1 Hz · shunt ch %2").arg(c.frequency_hz, 0, 'f', 0).arg(c.current_channel), t.box);
      info->setStyleSheet("color: gray");
      t.value = new QLabel("—", t.box);
      QFont big = t.value->font();
      big.setPointSizeF(big.pointSizeF() * 1.4);
      big.setBold(true);
      t.value->setFont(big);
      t.value->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
      head->addWidget(title);
      head->addWidget(info, 1);
      head->addWidget(t.value);
      v->addLayout(head);
      t.detail = new QLabel(t.box);
      t.detail->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
      v->addWidget(t.detail);
      t.plot = new PlotWidget(t.box);
      t.plot->setYLabel("RMS (mA)");
      t.plot->setYTickCount(4);
      t.plot->setYAuto(true, 20.0);  // at least 20 mA span: the ±10 % band stays in view
      t.plot->setYRange(0, 600);
      t.plot->setInteractive(true);
      t.history = std::make_unique<SeriesBuffer>(kHistoryCapacity);
      t.plot->addCurve(t.history.get(), kCurrentColor, "RMS current");
      v->addWidget(t.plot, 1);
      grid->addTile(t.box);
      tiles_.push_back(std::move(t));
    }
  }
  setWindowSeconds(20.0);
  clear();
}

void CoilPanel::setWindowSeconds(double seconds) {
  for (auto& t : tiles_) t.plot->setXWindow(seconds);
}

void CoilPanel::append(double time_s, const live::CoilMonitor& monitor) {
  for (int j = 0; j < coilCount() && j < monitor.coil_count(); ++j)
    tiles_[static_cast<std::size_t>(j)].history->append(time_s, 1e3 * monitor.reading(j).rms_a);
}

void CoilPanel::refresh(const live::CoilMonitor& monitor) {
  QStringList alarms;
  bool learning = false;
  for (int j = 0; j < coilCount() && j < monitor.coil_count(); ++j) {
    Tile& t = tiles_[static_cast<std::size_t>(j)];
    const live::CoilReading& r = monitor.reading(j);
    t.value->setText(t.history->empty() ? QStringLiteral("—") : QString("%1 mA").arg(1e3 * r.rms_a, 0, 'f', 1));
    QString detail;
    switch (r.state) {
      case live::CoilState::kLearning:
        detail = "<span style='color:gray'>learning nominal (median of the first 2 s)…</span>";
        learning = true;
        break;
      case live::CoilState::kOk:
        detail = QString("nominal %1 mA · %2 % · <span style='color:#008040'>ok</span>")
                     .arg(1e3 * r.nominal_rms_a, 0, 'f', 1)
                     .arg(QString::asprintf("%+.1f", 100.0 * r.deviation + 0.0).replace("-0.0", "±0.0").replace("+0.0", "±0.0"));
        break;
      case live::CoilState::kOffBand:
        detail = QString("nominal %1 mA · <b style='color:#c81e1e'>%2 % OFF BAND</b>")
                     .arg(1e3 * r.nominal_rms_a, 0, 'f', 1)
                     .arg(QString::asprintf("%+.1f", 100.0 * r.deviation));
        break;
      case live::CoilState::kSilent:
        detail = "<b style='color:#c81e1e'>OPEN OR SILENT (&lt; 1 mA)</b>";
        break;
    }
    t.detail->setText(detail);
    if (r.alarm() != t.alarm) {
      t.alarm = r.alarm();
      t.box->setStyleSheet(t.alarm ? kAlarmTileStyle : kTileStyle);
      t.plot->setBackground(t.alarm ? QColor(253, 240, 240) : QColor(Qt::white));
    }
    if (t.alarm) alarms << QString::fromStdString(monitor.describe(j)).toHtmlEscaped();
    // The nominal band, drawn once the nominal is known.
    const double nominal = std::isnan(r.nominal_rms_a) ? 0.0 : r.nominal_rms_a;
    if (nominal != t.marked_nominal_a) {
      t.marked_nominal_a = nominal;
      t.plot->clearMarkers();
      if (nominal > 0.0) {
        const double band = monitor.options().band_fraction;
        t.plot->addHorizontalMarker(1e3 * nominal, kBandColor, "nominal", Qt::DotLine);
        t.plot->addHorizontalMarker(1e3 * nominal * (1 + band), kBandColor,
                                    QString("+%1 %").arg(100 * band, 0, 'f', 0));
        t.plot->addHorizontalMarker(1e3 * nominal * (1 - band), kBandColor,
                                    QString("−%1 %").arg(100 * band, 0, 'f', 0));
        t.plot->setYAuto(true, 1e3 * nominal * 3 * band);
      }
    }
    if (on_screen(this)) t.plot->refresh();
  }
  if (!alarms.isEmpty()) {
    banner_->setText("<b>ALARM</b> — " + alarms.join("; "));
    banner_->setStyleSheet("QLabel { background: #c81e1e; color: white; padding: 6px; border-radius: 3px; }");
  } else if (tiles_.empty() || tiles_.front().history->empty()) {
    banner_->setText("Coil currents appear here once a source runs.");
    banner_->setStyleSheet("QLabel { color: gray; padding: 6px; }");
  } else {
    banner_->setText(learning ? "Learning each coil's nominal current (median of its first 2 s)…"
                              : QString("All coils within ±%1 % of nominal.")
                                    .arg(100 * monitor.options().band_fraction, 0, 'f', 0));
    banner_->setStyleSheet("QLabel { background: #e6f4ea; color: #0b5d1e; padding: 6px; border-radius: 3px; }");
  }
}

void CoilPanel::clear() {
  for (auto& t : tiles_) {
    t.history->clear();
    t.marked_nominal_a = 0.0;
    t.plot->clearMarkers();
    t.plot->setYAuto(true, 20.0);
    t.alarm = false;
    t.box->setStyleSheet(kTileStyle);
    t.plot->setBackground(QColor(Qt::white));
    t.value->setText("—");
    t.detail->setText({});
    t.plot->refresh();
  }
  banner_->setText("Coil currents appear here once a source runs.");
  banner_->setStyleSheet("QLabel { color: gray; padding: 6px; }");
}

}  // namespace metrack::ui
