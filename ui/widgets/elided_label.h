#pragma once
// A one-line plain-text label that elides ("…") instead of widening its
// layout: long rig placements, coil cards and messages stay readable in
// narrow tiles. Its tooltip, while the text is elided, is the whole text
// (as it is now, also after setText()), with the label's own tooltip, if it
// has one, below it (docs/dev/decisions/0043-layout-at-lab-screen-sizes.md).
#include <QEvent>
#include <QHelpEvent>
#include <QLabel>
#include <QPainter>
#include <QToolTip>

namespace metrack::ui {

class ElidedLabel : public QLabel {
 public:
  explicit ElidedLabel(const QString& text = {}, QWidget* parent = nullptr) : QLabel(text, parent) {
    setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    setTextFormat(Qt::PlainText);
  }
  QSize minimumSizeHint() const override { return {0, QLabel::minimumSizeHint().height()}; }

  bool elided() const {
    return fontMetrics().horizontalAdvance(text()) > contentsRect().width();
  }
  // What hovering shows: the whole text while it is elided.
  QString tip() const {
    if (!elided()) return toolTip();
    return toolTip().isEmpty() || toolTip() == text() ? text() : text() + "\n" + toolTip();
  }

 protected:
  bool event(QEvent* e) override {
    if (e->type() == QEvent::ToolTip) {
      const QString t = tip();
      if (t.isEmpty())
        QToolTip::hideText();
      else
        QToolTip::showText(static_cast<QHelpEvent*>(e)->globalPos(), t, this);
      return true;
    }
    return QLabel::event(e);
  }
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.setPen(palette().color(foregroundRole()));
    p.drawText(contentsRect(), alignment(),
               fontMetrics().elidedText(text(), Qt::ElideRight, contentsRect().width()));
  }
};

}  // namespace metrack::ui
