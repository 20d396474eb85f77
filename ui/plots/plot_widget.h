#pragma once
// A plot widget: strip charts (time series from SeriesBuffers, scrolling to
// the newest sample) and static curves (e.g. spectra, set as arrays). Its
// header names no plotting-library type: the QCustomPlot instance lives in
// the pimpl (plot_widget.cpp), so a Qwt backend could replace it where Qwt
// for Qt6 exists (docs/dev/decisions/0001-qt6-and-qcustomplot.md).
#include <memory>
#include <vector>

#include <QColor>
#include <QString>
#include <QWidget>

namespace metrack::ui {

class SeriesBuffer;

class PlotWidget : public QWidget {
  Q_OBJECT
 public:
  // The smallest plot that still reads, and every PlotWidget's minimum size
  // (docs/dev/decisions/0043-layout-at-lab-screen-sizes.md): layouts that
  // cannot give each plot that much put them in a scroll area.
  static constexpr int kMinWidthPx = 240;
  static constexpr int kMinHeightPx = 140;

  explicit PlotWidget(QWidget* parent = nullptr);
  ~PlotWidget() override;

  // A curve drawn from `series` (not owned; must outlive the widget).
  int addCurve(const SeriesBuffer* series, const QColor& color, const QString& name,
               bool dashed = false);
  // A curve whose points are given by setCurveData().
  int addStaticCurve(const QColor& color, const QString& name, bool dashed = false);
  void setCurveData(int curve, const std::vector<double>& x, const std::vector<double>& y);
  void setCurveVisible(int curve, bool visible);
  // How a static curve is drawn: a line (default), dots without a line (a
  // scatter: its x need not be sorted), or filled steps centred on each x (a
  // histogram).
  enum class CurveStyle { kLine, kDots, kBars };
  void setCurveStyle(int curve, CurveStyle style);
  void setCurveName(int curve, const QString& name);
  int curveCount() const;

  void setXLabel(const QString& label);
  void setYLabel(const QString& label);
  void setLogY(bool log);
  void setYTickCount(int count);  // approximate; fewer for short plots
  // Strip chart: the visible time span, ending at the newest sample.
  void setXWindow(double seconds);
  // Fixed x axis (no scrolling), e.g. a frequency band.
  void setXRange(double lo, double hi);
  void setYRange(double lo, double hi);
  // Fit the y axis to the visible data on every refresh (with a margin),
  // spanning at least min_span (linear axes).
  void setYAuto(bool on, double min_span = 0.0);
  // The automatic y axis never goes below `lo` (counts, magnitudes), and with
  // nothing to show it spans lo ... lo + min_span.
  void setYFloor(double lo);
  // The legend sits in one row above the plot, never over its curves.
  void setLegendVisible(bool visible);
  void setBackground(const QColor& color);

  // Markers: vertical (x) or horizontal (y) lines with an optional label.
  void addVerticalMarker(double x, const QColor& color, const QString& label = {},
                         Qt::PenStyle style = Qt::DashLine);
  void addHorizontalMarker(double y, const QColor& color, const QString& label = {},
                           Qt::PenStyle style = Qt::DashLine);
  void clearMarkers();

  // Between widget pixels (x, relative to canvas()) and plot x coordinates, for an
  // interaction drawn on top of the plot (e.g. dragging a marker); canvas() is the child
  // that receives the mouse events.
  double xAtPixel(double pixel_x) const;
  double pixelAtX(double x) const;
  QWidget* canvas() const;
  // Redraws the markers now (after clearMarkers / add...Marker, without new data).
  void replotMarkers();

  // Mouse zoom and drag (wheel / drag; double-click resets). Live, only the
  // y axis zooms and the x axis keeps scrolling; frozen (paused), both zoom
  // and refresh() no longer moves the axes.
  void setInteractive(bool on);
  void setFrozen(bool frozen);
  bool frozen() const;
  void resetView();

  // Redraws from the series; called by a timer, never per sample. A hidden
  // plot (a view in a background tab) takes the data but draws only when it
  // is shown again.
  void refresh();
  // How many times the plot has been drawn (for tests of the redraw rates).
  int drawCount() const;
  // Points the curve holds after the last refresh (for tests).
  int pointCount(int curve) const;
  // Visible x range (for tests).
  std::pair<double, double> xRange() const;
  std::pair<double, double> yRange() const;
  // The narrowest space in pixels between two neighbouring x tick labels
  // as the axis is laid out at the plot's size (it draws the plot first;
  // negative: they overlap; a large number with fewer than two labels). For
  // the layout tests: labels must not run together ("73007400").
  int xTickLabelGapPx() const;
  // The y axis' label, the curves' values, the names the legend shows (none
  // while hidden), top to bottom (for tests).
  QString yLabel() const;
  std::vector<double> curveValues(int curve) const;
  std::vector<QString> legendNames() const;
  // The whole text of the elided marker label at `pos` (plot pixels), if any:
  // what its tooltip shows.
  QString markerTip(const QPoint& pos) const;
  // Whether `upper` is drawn above `lower` (for tests).
  bool drawnAbove(int upper, int lower) const;

 protected:
  void showEvent(QShowEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  // As many x ticks as labels of the axis' width fit with room between them,
  // and as many legend items in a row as fit.
  void adaptXTicks();
  void adaptLegend();
  struct Impl;
  std::unique_ptr<Impl> d_;
};

}  // namespace metrack::ui
