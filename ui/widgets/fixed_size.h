#pragma once
// Labels whose text changes on every redraw, sized once. Qt's setText() asks
// the layout to recompute (QWidget::updateGeometry) unless the widget has a
// fixed size; with eight distance tiles at 30 Hz those relayouts took ~13 %
// of the studio's GUI thread.
#include <QFontMetrics>
#include <QLabel>
#include <QStringList>

#include <algorithm>

namespace metrack::ui {

// Fixes the label's size to what the widest of `texts` needs in its font.
inline void fix_label_size(QLabel* label, const QStringList& texts) {
  const QFontMetrics fm(label->font());
  int width = 0;
  for (const QString& t : texts) width = std::max(width, fm.horizontalAdvance(t));
  const QMargins m = label->contentsMargins();
  label->setFixedSize(width + m.left() + m.right() + 2 * label->margin() + 2,
                      label->sizeHint().height());
}

}  // namespace metrack::ui
