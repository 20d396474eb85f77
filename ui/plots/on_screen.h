#pragma once

#include <QRect>
#include <QWidget>

namespace metrack::ui {

// Whether any part of `w` lies inside its window, clipped by every parent.
// isVisible() alone is not enough: Qt does not hide a dock that sits behind
// another dock's tab, it moves it out of the window, so a view in a background
// tab stays "visible". (visibleRegion() would not do either: it also leaves
// out what the widget's own children cover.) Views that cost CPU to update
// (plots, spectra) ask this instead.
inline bool on_screen(const QWidget* w) {
  if (!w->isVisible()) return false;
  QRect r = w->rect();
  for (const QWidget* c = w; !c->isWindow() && c->parentWidget(); c = c->parentWidget()) {
    r.translate(c->pos());
    r &= c->parentWidget()->rect();
    if (r.isEmpty()) return false;
  }
  return true;
}

}  // namespace metrack::ui
