#pragma once
// Channel health: per sensor element (rows) and carrier (columns) the SNR of
// the carrier phasor and the quadrature (phase) residual, then per input
// channel whether it clipped or carried NaN/Inf in the last 2 s; below, the
// pairs' |z|²-weighted phase residual. Every figure comes from
// io::ChannelHealth; this view formats and colours them.
#include <QLabel>
#include <QTableWidget>
#include <QWidget>

#include "io/live/channel_health.h"

namespace metrack::ui {

class HealthPanel : public QWidget {
  Q_OBJECT
 public:
  // Display thresholds (colours only; nothing is decided from them). An
  // entry near a field null has little SNR by geometry, so only an SNR below
  // 0 dB (carrier under the noise) is red. The phase residual of an entry
  // below kResidualMinSnrDb is mostly noise (about 1/sqrt(2 SNR) rad) and is
  // not coloured.
  static constexpr double kSnrWarnDb = 10.0, kSnrBadDb = 0.0;
  static constexpr double kResidualMinSnrDb = 20.0;
  static constexpr double kResidualWarnDeg = 15.0, kResidualBadDeg = 30.0;

  HealthPanel(const io::ChannelHealth& health, const Rig& rig, QWidget* parent = nullptr);
  void refresh(const io::ChannelHealth& health);
  QTableWidget* table() const { return table_; }
  // Row: element (rig order) then shunt; column: carrier, then clip, NaN.
  QString cellText(int row, int column) const;

 private:
  QTableWidget* table_ = nullptr;
  QTableWidget* pairs_ = nullptr;
  QLabel* summary_ = nullptr;
  int carriers_ = 0, elements_ = 0, shunts_ = 0;
  int sensors_ = 0;
};

}  // namespace metrack::ui
