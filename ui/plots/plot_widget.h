#pragma once
// A strip-chart plot widget. Its header names no plotting-library type: the
// QCustomPlot instance lives in the pimpl (plot_widget.cpp), so a Qwt backend
// could replace it where Qwt for Qt6 exists (DESIGN 1).
#include <memory>

#include <QColor>
#include <QString>
#include <QWidget>

namespace metrack::ui {

class SeriesBuffer;

class PlotWidget : public QWidget {
  Q_OBJECT
 public:
  explicit PlotWidget(QWidget* parent = nullptr);
  ~PlotWidget() override;

  // Adds a curve drawn from `series` (not owned; must outlive the widget).
  int addCurve(const SeriesBuffer* series, const QColor& color, const QString& name,
               bool dashed = false);
  void setYLabel(const QString& label);
  void setXWindow(double seconds);  // the visible time span, ending at the newest sample
  void setYRange(double lo, double hi);
  // Redraws from the series; called by a timer, never per sample.
  void refresh();
  // Number of points the curve holds after the last refresh (for tests).
  int pointCount(int curve) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> d_;
};

}  // namespace metrack::ui
