#include "ui/live/health_panel.h"

#include <cmath>

#include <QHeaderView>
#include <QVBoxLayout>

namespace metrack::ui {

const QColor HealthPanel::kGood(255, 255, 255);
const QColor HealthPanel::kWarn(255, 243, 205);
const QColor HealthPanel::kBad(248, 215, 218);
const QColor HealthPanel::kIdle(245, 245, 245);

namespace {
QColor colour_of(live::Verdict v) {
  switch (v) {
    case live::Verdict::kOk:
      return HealthPanel::kGood;
    case live::Verdict::kWarn:
      return HealthPanel::kWarn;
    case live::Verdict::kBad:
      return HealthPanel::kBad;
    case live::Verdict::kUnknown:
      break;
  }
  return HealthPanel::kIdle;
}

QString snr_text(double db) {
  if (std::isnan(db)) return QStringLiteral("—");
  if (!std::isfinite(db)) return QStringLiteral("< 0 dB");
  return QString("%1 dB").arg(db, 0, 'f', 0);
}
}  // namespace

HealthPanel::HealthPanel(const live::ChannelHealth& health, const Rig& rig, QWidget* parent)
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
      "Per element and carrier: <b>SNR</b> of the carrier phasor · <b>φ</b> quadrature residual "
      "(<span style='color:gray'>grey: little signal there, which is geometry</span>). Coloured "
      "only what is wrong: <span style='background:#fff3cd'>&nbsp;suspect&nbsp;</span> "
      "<span style='background:#f8d7da'>&nbsp;fault&nbsp;</span> "
      "<span style='color:gray'>(hover for details)</span>");
  summary_->setToolTip(
      "SNR: the carrier phasor's signal-to-noise ratio in the matched filter's noise bandwidth "
      "fs/L (25 Hz), "
      "from a 2 s spectrum of the raw channel (noise: median density between the carriers). A low "
      "SNR at one "
      "carrier is expected where the element's axis lies across that coil's field, and is not "
      "coloured.\n"
      "φ: quadrature residual, the |z|²-weighted RMS angle of X/I to its expected axis over the "
      "last second; "
      "an entry is coloured near quadrature only (above 45° and three times what its SNR "
      "explains): "
      "a carrier close to an element's resonance has a real residual of 15-25° while limbs move. "
      "The "
      "pair figure below is coloured above 15° (30°), also beyond three times what noise "
      "explains.\n"
      "element: a fault when the element sees none of the carriers its node's other elements see "
      "(dead, "
      "disconnected, wrong channel), suspect when its best carrier is 25 dB below theirs or its "
      "noise floor "
      "(in T/√Hz) stands 15 dB (25 dB) above the other elements'.\n"
      "clip / NaN: frames with a clipped or non-finite sample in the last 2 s.");
  v->addWidget(summary_);

  table_ = new QTableWidget(elements_ + shunts_, carriers_ + 3, this);
  table_->setObjectName("healthTable");
  QStringList cols;
  for (int k = 0; k < carriers_; ++k)
    cols << QString("%1\n%2 Hz")
                .arg(QString::fromStdString(health.coil_name(k)))
                .arg(health.carrier_hz(k), 0, 'f', 0);
  cols << "element"
       << "clip"
       << "NaN";
  table_->setHorizontalHeaderLabels(cols);
  QStringList rows;
  for (int e = 0; e < elements_; ++e)
    rows << QString("%1 · ch %2")
                .arg(QString::fromStdString(health.element_name(e)))
                .arg(health.element_channel(e));
  for (int j = 0; j < shunts_; ++j)
    rows << QString("shunt %1 · ch %2")
                .arg(QString::fromStdString(health.coil_name(j)))
                .arg(health.shunt_channel(j));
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

QString HealthPanel::cellText(int row, int column) const {
  return table_->item(row, column)->text();
}

QColor HealthPanel::cellColour(int row, int column) const {
  return table_->item(row, column)->background().color();
}

int HealthPanel::flaggedCells() const {
  int n = 0;
  for (const QTableWidget* t : {table_, pairs_})
    for (int r = 0; r < t->rowCount(); ++r)
      for (int c = 0; c < t->columnCount(); ++c) {
        const QColor bg = t->item(r, c)->background().color();
        n += bg == kWarn || bg == kBad;
      }
  return n;
}

void HealthPanel::refresh(const live::ChannelHealth& h) {
  const QColor faint(140, 140, 140), plain(0, 0, 0);
  for (int e = 0; e < elements_; ++e) {
    for (int k = 0; k < carriers_; ++k) {
      const double snr = h.snr_db(e, k);
      const double phi = h.phase_residual_rms_deg(e, k);
      QTableWidgetItem* item = table_->item(e, k);
      item->setText(
          snr_text(snr) + "  " +
          (std::isnan(phi) ? QStringLiteral("φ —") : QString("φ %1°").arg(phi, 0, 'f', 1)));
      item->setForeground(!(snr >= kFaintSnrDb) ? faint : plain);
      const live::Verdict v = h.phase_verdict(e, k);
      item->setBackground(std::isnan(snr) && std::isnan(phi) ? kIdle
                          : v == live::Verdict::kUnknown       ? kGood
                                                             : colour_of(v));
    }
    const live::ElementStatus status = h.element_status(e);
    QTableWidgetItem* item = table_->item(e, carriers_);
    item->setText(QString::fromStdString(status.text));
    item->setToolTip(QString::fromStdString(status.text));
    item->setBackground(colour_of(status.verdict));
  }
  for (int j = 0; j < shunts_; ++j) {
    const int row = elements_ + j;
    for (int k = 0; k < carriers_ + 1; ++k) {
      QTableWidgetItem* item = table_->item(row, k);
      if (k != j) {
        item->setText({});
        item->setBackground(kIdle);
        continue;
      }
      // The coil view judges the currents; here the shunt's SNR is shown only.
      item->setText(snr_text(h.shunt_snr_db(j)));
      item->setBackground(kGood);
    }
  }
  for (int r = 0; r < elements_ + shunts_; ++r) {
    const int ch = r < elements_ ? h.element_channel(r) : h.shunt_channel(r - elements_);
    const int clipped = h.clipped_frames(ch), bad = h.nonfinite_frames(ch);
    QTableWidgetItem* c = table_->item(r, carriers_ + 1);
    c->setText(clipped ? QString("CLIP ×%1").arg(clipped) : QStringLiteral("ok"));
    c->setBackground(clipped ? kBad : kGood);
    QTableWidgetItem* n = table_->item(r, carriers_ + 2);
    n->setText(bad ? QString("NaN ×%1").arg(bad) : QStringLiteral("ok"));
    n->setBackground(bad ? kBad : kGood);
  }
  for (int p = 0; p < pairs_->rowCount() * sensors_; ++p) {
    const double phi = h.pair_phase_residual_rms_deg(p);
    QTableWidgetItem* item = pairs_->item(p / sensors_, p % sensors_);
    item->setText(std::isnan(phi) ? QStringLiteral("—") : QString("%1°").arg(phi, 0, 'f', 1));
    const live::Verdict v = h.pair_phase_verdict(p);
    item->setBackground(std::isnan(phi)              ? kIdle
                        : v == live::Verdict::kUnknown ? kGood
                                                     : colour_of(v));
  }
}

}  // namespace metrack::ui
