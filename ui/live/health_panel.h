#pragma once
// Channel health: per sensor element (rows) and carrier (columns) the SNR of
// the carrier phasor and the quadrature (phase) residual, then per element its
// verdict (sees the carriers its node sees, noise floor), and per input
// channel whether it clipped or carried NaN/Inf in the last 2 s; below, the
// pairs' |z|²-weighted phase residual. Every figure and every verdict comes
// from live::ChannelHealth (judged against what the geometry allows); this view
// formats them and colours by the verdicts.
#include <QLabel>
#include <QTableWidget>
#include <QWidget>

#include "core/live/channel_health.h"

namespace metrack::ui {

class HealthPanel : public QWidget {
  Q_OBJECT
 public:
  // Below this SNR an entry's text is grey: little signal there, which is
  // geometry (the element's axis across that coil's field), not a fault.
  static constexpr double kFaintSnrDb = 10.0;
  static const QColor kGood, kWarn, kBad, kIdle;

  HealthPanel(const live::ChannelHealth& health, const Rig& rig, QWidget* parent = nullptr);
  void refresh(const live::ChannelHealth& health);
  QTableWidget* table() const { return table_; }
  // Row: element (rig order) then shunt; column: carrier, then element
  // status, clip, NaN.
  QString cellText(int row, int column) const;
  QColor cellColour(int row, int column) const;
  // Cells of either table coloured warn or bad.
  int flaggedCells() const;

 private:
  QTableWidget* table_ = nullptr;
  QTableWidget* pairs_ = nullptr;
  QLabel* summary_ = nullptr;
  int carriers_ = 0, elements_ = 0, shunts_ = 0;
  int sensors_ = 0;
};

}  // namespace metrack::ui
