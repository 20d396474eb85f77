#include "ui/live/health_panel.h"

#include <cmath>

#include <QHeaderView>
#include <QVBoxLayout>

namespace metrack::ui {

namespace {
const QColor kGood(255, 255, 255);
const QColor kWarn(255, 243, 205);
const QColor kBad(248, 215, 218);
const QColor kIdle(245, 245, 245);

QString snr_text(double db) {
  if (std::isnan(db)) return QStringLiteral("—");
  if (!std::isfinite(db)) return QStringLiteral("< 0 dB");
  return QString("%1 dB").arg(db, 0, 'f', 0);
}
}  // namespace

HealthPanel::HealthPanel(const io::ChannelHealth& health, const Rig& rig, QWidget* parent)
    : QWidget(parent) {
  carriers_ = health.carrier_count();
  elements_ = health.element_count();
  shunts_ = rig.coil_count();
  sensors_ = static_cast<int>(rig.sensors.size());
  auto* v = new QVBoxLayout(this);
  v->setContentsMargins(4, 4, 4, 4);
  summary_ = new QLabel(this);
  summary_->setWordWrap(true);
  summary_->setText(
      "Per element and carrier: <b>SNR</b> of the carrier phasor · <b>φ</b> quadrature residual. "
      "<span style='background:#fff3cd'>&nbsp;SNR &lt; 10 dB or φ &gt; 15°&nbsp;</span> "
      "<span style='background:#f8d7da'>&nbsp;under the noise or φ &gt; 30°&nbsp;</span> "
      "<span style='color:gray'>(hover for details)</span>");
  summary_->setToolTip(
      "SNR: the carrier phasor's signal-to-noise ratio in the matched filter's noise bandwidth fs/L (25 Hz), "
      "from a 2 s spectrum of the raw channel (noise: median density between the carriers).\n"
      "φ: quadrature residual, the RMS angle of X/I to its expected axis over the last second, valid frames only; "
      "coloured only where SNR ≥ 20 dB (below, it is mostly noise; low SNR is expected near a field null).\n"
      "clip / NaN: frames with a clipped or non-finite sample in the last 2 s.");
  v->addWidget(summary_);

  table_ = new QTableWidget(elements_ + shunts_, carriers_ + 2, this);
  table_->setObjectName("healthTable");
  QStringList cols;
  for (int k = 0; k < carriers_; ++k)
    cols << QString("%1\n%2 Hz").arg(QString::fromStdString(health.coil_name(k))).arg(health.carrier_hz(k), 0, 'f', 0);
  cols << "clip" << "NaN";
  table_->setHorizontalHeaderLabels(cols);
  QStringList rows;
  for (int e = 0; e < elements_; ++e)
    rows << QString("%1 · ch %2").arg(QString::fromStdString(health.element_name(e))).arg(health.element_channel(e));
  for (int j = 0; j < shunts_; ++j)
    rows << QString("shunt %1 · ch %2").arg(QString::fromStdString(health.coil_name(j))).arg(health.shunt_channel(j));
  table_->setVerticalHeaderLabels(rows);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionMode(QAbstractItemView::NoSelection);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->verticalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->verticalHeader()->setMinimumSectionSize(18);
  QFont small = table_->font();
  small.setPointSizeF(small.pointSizeF() * 0.9);
  for (int r = 0; r < table_->rowCount(); ++r) {
    for (int c = 0; c < table_->columnCount(); ++c) {
      auto* item = new QTableWidgetItem(QStringLiteral("—"));
      item->setTextAlignment(Qt::AlignCenter);
      item->setFont(small);
      table_->setItem(r, c, item);
    }
  }
  v->addWidget(table_, 1);

  auto* label = new QLabel("Pair phase residual (|z|²-weighted RMS, last second):", this);
  v->addWidget(label);
  pairs_ = new QTableWidget(static_cast<int>(rig.actuators.size()), sensors_, this);
  QStringList pc, pr;
  for (const auto& s : rig.sensors) pc << QString::fromStdString(s.name);
  for (const auto& a : rig.actuators) pr << QString::fromStdString(a.name);
  pairs_->setHorizontalHeaderLabels(pc);
  pairs_->setVerticalHeaderLabels(pr);
  pairs_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  pairs_->setSelectionMode(QAbstractItemView::NoSelection);
  pairs_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  for (int r = 0; r < pairs_->rowCount(); ++r)
    for (int c = 0; c < pairs_->columnCount(); ++c) {
      auto* item = new QTableWidgetItem(QStringLiteral("—"));
      item->setTextAlignment(Qt::AlignCenter);
      pairs_->setItem(r, c, item);
    }
  pairs_->setFixedHeight(pairs_->horizontalHeader()->sizeHint().height() +
                         pairs_->rowCount() * pairs_->verticalHeader()->defaultSectionSize() + 4);
  v->addWidget(pairs_);
}

QString HealthPanel::cellText(int row, int column) const { return table_->item(row, column)->text(); }

void HealthPanel::refresh(const io::ChannelHealth& h) {
  for (int e = 0; e < elements_; ++e) {
    for (int k = 0; k < carriers_; ++k) {
      const double snr = h.snr_db(e, k);
      const double phi = h.phase_residual_rms_deg(e, k);
      QTableWidgetItem* item = table_->item(e, k);
      item->setText(snr_text(snr) + "  " +
                    (std::isnan(phi) ? QStringLiteral("φ —") : QString("φ %1°").arg(phi, 0, 'f', 1)));
      const bool judge_phi = snr >= kResidualMinSnrDb;
      QColor bg = kGood;
      if (std::isnan(snr) && std::isnan(phi))
        bg = kIdle;
      else if (snr < kSnrBadDb || (judge_phi && phi > kResidualBadDeg))
        bg = kBad;
      else if (snr < kSnrWarnDb || (judge_phi && phi > kResidualWarnDeg))
        bg = kWarn;
      item->setBackground(bg);
    }
  }
  for (int j = 0; j < shunts_; ++j) {
    const int row = elements_ + j;
    for (int k = 0; k < carriers_; ++k) {
      QTableWidgetItem* item = table_->item(row, k);
      if (k != j) {
        item->setText({});
        item->setBackground(kIdle);
        continue;
      }
      const double snr = h.shunt_snr_db(j);
      item->setText(snr_text(snr));
      item->setBackground(std::isnan(snr) ? kIdle : snr < kSnrBadDb ? kBad : snr < kSnrWarnDb ? kWarn : kGood);
    }
  }
  for (int r = 0; r < elements_ + shunts_; ++r) {
    const int ch = r < elements_ ? h.element_channel(r) : h.shunt_channel(r - elements_);
    const int clipped = h.clipped_frames(ch), bad = h.nonfinite_frames(ch);
    QTableWidgetItem* c = table_->item(r, carriers_);
    c->setText(clipped ? QString("CLIP ×%1").arg(clipped) : QStringLiteral("ok"));
    c->setBackground(clipped ? kBad : kGood);
    QTableWidgetItem* n = table_->item(r, carriers_ + 1);
    n->setText(bad ? QString("NaN ×%1").arg(bad) : QStringLiteral("ok"));
    n->setBackground(bad ? kBad : kGood);
  }
  for (int p = 0; p < pairs_->rowCount() * sensors_; ++p) {
    const double phi = h.pair_phase_residual_rms_deg(p);
    QTableWidgetItem* item = pairs_->item(p / sensors_, p % sensors_);
    item->setText(std::isnan(phi) ? QStringLiteral("—") : QString("%1°").arg(phi, 0, 'f', 1));
    item->setBackground(std::isnan(phi) ? kIdle : phi > kResidualBadDeg ? kBad : phi > kResidualWarnDeg ? kWarn : kGood);
  }
}

}  // namespace metrack::ui
