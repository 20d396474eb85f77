#include "ui/plots/plot_widget.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include <qcustomplot.h>
#include <QEvent>
#include <QFontMetrics>
#include <QHelpEvent>
#include <QResizeEvent>
#include <QToolTip>
#include <QVBoxLayout>

#include "ui/plots/on_screen.h"
#include "ui/plots/series_buffer.h"

namespace metrack::ui {

namespace {
constexpr int kMarkerLabelMaxPx = 110;  // fits along a plot of PlotWidget::kMinHeightPx
constexpr double kYMargin = 0.08;  // fraction of the span added above and below in auto range

// A marker's label: small, in a darker shade of its line, clipped to the
// plot; the caller places it.
QCPItemText* marker_label(QCustomPlot* plot, const QFont& base, const QString& label,
                          const QColor& color) {
  auto* text = new QCPItemText(plot);
  text->setText(label);
  QFont f = base;
  f.setPointSizeF(f.pointSizeF() * 0.75);
  text->setFont(f);
  text->setColor(color.darker(130));
  text->setClipToAxisRect(true);
  return text;
}
}  // namespace

struct PlotWidget::Impl {
  QCustomPlot* plot = nullptr;
  struct Curve {
    const SeriesBuffer* series = nullptr;  // null: static curve
    QCPGraph* graph = nullptr;
    bool sorted = true;  // its x ascends (false for dots)
  };
  std::vector<Curve> curves;
  std::vector<QCPAbstractItem*> markers;
  double window_s = 10.0;
  bool strip = true;  // scrolling time axis
  bool y_auto = false;
  double y_min_span = 0.0;
  std::optional<double> y_floor;
  std::vector<std::pair<QCPItemText*, QString>> marker_tips;  // elided labels, whole texts
  QCPLayoutGrid* legend_row = nullptr;  // the legend's row above the axes (setLegendVisible)
  double y_lo = 0.0, y_hi = 1.0;  // the configured fixed range
  bool log_y = false;
  bool frozen = false;
  bool user_y = false;   // the user zoomed or dragged: keep their y range
  QVector<double> t, v;  // scratch, reused
  bool stale = false;    // refreshed while hidden: draw when shown
  int draws = 0;
};

PlotWidget::PlotWidget(QWidget* parent) : QWidget(parent), d_(std::make_unique<Impl>()) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  d_->plot = new QCustomPlot(this);
  // The plot's own minimum (its legend's width in one row, its labels) does
  // not decide the layout: every plot gets at least kMinWidthPx x
  // kMinHeightPx, and the legend wraps to its width (adaptLegend).
  d_->plot->setMinimumSize(1, 1);
  setMinimumSize(kMinWidthPx, kMinHeightPx);
  d_->plot->setNoAntialiasingOnDrag(true);
  d_->plot->setPlottingHint(QCP::phFastPolylines, true);
  // QCustomPlot's default repaints each plot at once, one flush to the window
  // system per plot; update() lets Qt paint every plot of a tick in one pass
  // (the studio's GUI thread spent ~20 % of its time in those repaints).
  d_->plot->setPlottingHint(QCP::phImmediateRefresh, false);
  connect(d_->plot, &QCustomPlot::afterReplot, this, [this] { ++d_->draws; });
  d_->plot->xAxis->setLabel("time (s)");
  d_->plot->axisRect()->setAutoMargins(QCP::msLeft | QCP::msBottom);
  d_->plot->axisRect()->setMargins(QMargins(0, 8, 10, 0));
  QFont tick = font();
  tick.setPointSizeF(tick.pointSizeF() * 0.85);
  d_->plot->xAxis->setTickLabelFont(tick);
  d_->plot->yAxis->setTickLabelFont(tick);
  d_->plot->xAxis->setLabelFont(tick);
  d_->plot->yAxis->setLabelFont(tick);
  d_->plot->legend->setFont(tick);
  // The legend holds items only while it is shown: QCustomPlot measures every
  // item's text at each replot even when the legend is hidden (~4 % of the
  // studio's GUI thread for the legends nobody saw).
  d_->plot->setAutoAddPlottableToLegend(false);
  d_->plot->legend->setVisible(false);
  // The legend in a row of its own above the axis rect (one line, items side
  // by side): inside the axis rect it covered the curves of small plots
  // (docs/dev/decisions/0043-layout-at-lab-screen-sizes.md).
  d_->plot->legend->setFillOrder(QCPLegend::foColumnsFirst);
  d_->plot->legend->setBorderPen(Qt::NoPen);
  d_->plot->legend->setBrush(Qt::NoBrush);
  d_->plot->legend->setMargins(QMargins(2, 0, 2, 0));
  d_->plot->legend->setRowSpacing(0);
  d_->plot->legend->setColumnSpacing(6);
  layout->addWidget(d_->plot);
  d_->plot->installEventFilter(this);
  connect(d_->plot, &QCustomPlot::mouseWheel, this, [this] { d_->user_y = true; });
  connect(d_->plot, &QCustomPlot::mousePress, this, [this] { d_->user_y = true; });
  connect(d_->plot, &QCustomPlot::mouseDoubleClick, this, [this] {
    resetView();
    refresh();
  });
}

PlotWidget::~PlotWidget() = default;

int PlotWidget::addCurve(const SeriesBuffer* series, const QColor& color, const QString& name,
                         bool dashed) {
  QCPGraph* g = d_->plot->addGraph();
  // Width-1 pens take the raster engine's fast path for polylines: thicker
  // or antialiased strokes cost several times more at 30 redraws a second.
  QPen pen(color);
  pen.setWidthF(1.0);
  if (dashed) pen.setStyle(Qt::DashLine);
  g->setPen(pen);
  g->setName(name);
  g->setAdaptiveSampling(true);
  if (d_->plot->legend->visible()) g->addToLegend();
  d_->curves.push_back({series, g});
  adaptLegend();
  return static_cast<int>(d_->curves.size()) - 1;
}

int PlotWidget::addStaticCurve(const QColor& color, const QString& name, bool dashed) {
  return addCurve(nullptr, color, name, dashed);
}

void PlotWidget::setCurveData(int curve, const std::vector<double>& x,
                              const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  d_->t.resize(static_cast<int>(n));
  d_->v.resize(static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) {
    d_->t[static_cast<int>(i)] = x[i];
    // Zero has no place on a log axis: show it as a gap.
    d_->v[static_cast<int>(i)] = (d_->log_y && !(y[i] > 0.0)) ? std::nan("") : y[i];
  }
  const auto& c = d_->curves.at(static_cast<std::size_t>(curve));
  c.graph->setData(d_->t, d_->v, c.sorted);
}

void PlotWidget::setCurveStyle(int curve, CurveStyle style) {
  auto& c = d_->curves.at(static_cast<std::size_t>(curve));
  QCPGraph* g = c.graph;
  const QColor color = g->pen().color();
  c.sorted = style != CurveStyle::kDots;
  switch (style) {
    case CurveStyle::kLine:
      g->setLineStyle(QCPGraph::lsLine);
      g->setScatterStyle(QCPScatterStyle::ssNone);
      g->setBrush(Qt::NoBrush);
      break;
    case CurveStyle::kDots:
      g->setLineStyle(QCPGraph::lsNone);
      g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, color, color, 3));
      g->setAdaptiveSampling(false);
      break;
    case CurveStyle::kBars: {
      g->setLineStyle(QCPGraph::lsStepCenter);
      QColor fill = color;
      fill.setAlpha(90);
      g->setBrush(fill);
      break;
    }
  }
}

void PlotWidget::setCurveVisible(int curve, bool visible) {
  QCPGraph* g = d_->curves.at(static_cast<std::size_t>(curve)).graph;
  g->setVisible(visible);
  if (visible && d_->plot->legend->visible())
    g->addToLegend();
  else
    g->removeFromLegend();
  adaptLegend();
}

void PlotWidget::setCurveName(int curve, const QString& name) {
  d_->curves.at(static_cast<std::size_t>(curve)).graph->setName(name);
}

int PlotWidget::curveCount() const {
  return static_cast<int>(d_->curves.size());
}

void PlotWidget::setXLabel(const QString& label) {
  d_->plot->xAxis->setLabel(label);
}
void PlotWidget::setYLabel(const QString& label) {
  d_->plot->yAxis->setLabel(label);
}

void PlotWidget::setLogY(bool log) {
  d_->log_y = log;
  QCPAxis* y = d_->plot->yAxis;
  if (log) {
    y->setScaleType(QCPAxis::stLogarithmic);
    QSharedPointer<QCPAxisTickerLog> ticker(new QCPAxisTickerLog);
    y->setTicker(ticker);
    y->setNumberFormat("eb");  // 10^k
    y->setNumberPrecision(0);
  } else {
    y->setScaleType(QCPAxis::stLinear);
    y->setTicker(QSharedPointer<QCPAxisTicker>(new QCPAxisTicker));
    y->setNumberFormat("gb");
    y->setNumberPrecision(6);
  }
}

void PlotWidget::setYTickCount(int count) {
  d_->plot->yAxis->ticker()->setTickCount(count);
}

void PlotWidget::setXWindow(double seconds) {
  d_->strip = true;
  d_->window_s = seconds;
}

void PlotWidget::setXRange(double lo, double hi) {
  d_->strip = false;
  d_->plot->xAxis->setRange(lo, hi);
  adaptXTicks();
}

void PlotWidget::setYRange(double lo, double hi) {
  d_->y_lo = lo;
  d_->y_hi = hi;
  d_->plot->yAxis->setRange(lo, hi);
}

void PlotWidget::setYAuto(bool on, double min_span) {
  d_->y_auto = on;
  d_->y_min_span = min_span;
}

void PlotWidget::setYFloor(double lo) {
  d_->y_floor = lo;
}

void PlotWidget::setLegendVisible(bool visible) {
  // A row of its own above the axis rect, holding the legend and a spacer:
  // a layout column is no wider than its narrowest element's maximum, so the
  // legend alone in the plot's column would make the axis rect as narrow.
  QCPLayoutGrid* layout = d_->plot->plotLayout();
  if (!d_->legend_row) {
    d_->legend_row = new QCPLayoutGrid;
    d_->plot->axisRect()->insetLayout()->take(d_->plot->legend);
    d_->legend_row->addElement(0, 0, d_->plot->legend);
    d_->legend_row->addElement(0, 1, new QCPLayoutElement(d_->plot));
    d_->legend_row->setColumnStretchFactor(0, 1.0);
    d_->legend_row->setColumnStretchFactor(1, 0.001);
    d_->legend_row->setMargins(QMargins(0, 0, 0, 0));
  }
  const bool placed = layout->elementCount() > 1 && layout->element(0, 0) == d_->legend_row;
  if (visible && !placed) {
    layout->insertRow(0);
    layout->addElement(0, 0, d_->legend_row);
    layout->setRowStretchFactor(0, 0.001);  // as high as its text, no more
    layout->setRowSpacing(0);
  } else if (!visible && placed) {
    layout->take(d_->legend_row);
    layout->simplify();
  }
  d_->plot->legend->setVisible(visible);
  d_->plot->legend->clearItems();
  if (!visible) return;
  for (const auto& c : d_->curves)
    if (c.graph->visible()) c.graph->addToLegend();
  adaptLegend();
}

void PlotWidget::setBackground(const QColor& color) {
  d_->plot->axisRect()->setBackground(QBrush(color));
}

void PlotWidget::addVerticalMarker(double x, const QColor& color, const QString& label,
                                   Qt::PenStyle style) {
  auto* line = new QCPItemStraightLine(d_->plot);
  line->point1->setCoords(x, 0.0);
  line->point2->setCoords(x, 1.0);
  QPen pen(color);
  pen.setStyle(style);
  line->setPen(pen);
  line->setClipToAxisRect(true);
  d_->markers.push_back(line);
  if (label.isEmpty()) return;
  // Along the line, from the top of the plot, in plot x and axis-rect y.
  // Along the line a long label (an event's annotation) would run out of
  // the plot: elided, its whole text the label's tooltip (eventFilter).
  const QString shown =
      QFontMetrics(font()).elidedText(label, Qt::ElideRight, kMarkerLabelMaxPx);
  QCPItemText* text = marker_label(d_->plot, font(), shown, color);
  d_->markers.push_back(text);
  if (shown != label) d_->marker_tips.emplace_back(text, label);
  text->position->setTypeX(QCPItemPosition::ptPlotCoords);
  text->position->setTypeY(QCPItemPosition::ptAxisRectRatio);
  text->position->setCoords(x, 0.01);
  text->setRotation(-90);
  text->setPositionAlignment(Qt::AlignRight | Qt::AlignBottom);
}

void PlotWidget::addHorizontalMarker(double y, const QColor& color, const QString& label,
                                     Qt::PenStyle style) {
  auto* line = new QCPItemStraightLine(d_->plot);
  line->point1->setCoords(0.0, y);
  line->point2->setCoords(1.0, y);
  QPen pen(color);
  pen.setStyle(style);
  line->setPen(pen);
  d_->markers.push_back(line);
  if (label.isEmpty()) return;
  // Above the line, at the left, in axis-rect x and plot y.
  QCPItemText* text = marker_label(d_->plot, font(), label, color);
  d_->markers.push_back(text);
  text->position->setTypeX(QCPItemPosition::ptAxisRectRatio);
  text->position->setTypeY(QCPItemPosition::ptPlotCoords);
  text->position->setCoords(0.01, y);
  text->setPositionAlignment(Qt::AlignLeft | Qt::AlignBottom);
}

void PlotWidget::clearMarkers() {
  for (QCPAbstractItem* m : d_->markers) d_->plot->removeItem(m);
  d_->markers.clear();
  d_->marker_tips.clear();
}

double PlotWidget::xAtPixel(double pixel_x) const {
  return d_->plot->xAxis->pixelToCoord(pixel_x);
}

double PlotWidget::pixelAtX(double x) const {
  return d_->plot->xAxis->coordToPixel(x);
}

QWidget* PlotWidget::canvas() const {
  return d_->plot;
}

void PlotWidget::replotMarkers() {
  d_->plot->replot(QCustomPlot::rpQueuedReplot);
}

void PlotWidget::setInteractive(bool on) {
  d_->plot->setInteractions(on ? (QCP::iRangeDrag | QCP::iRangeZoom) : QCP::Interactions());
  setFrozen(d_->frozen);
}

void PlotWidget::setFrozen(bool frozen) {
  d_->frozen = frozen;
  const Qt::Orientations o =
      (frozen || !d_->strip) ? (Qt::Horizontal | Qt::Vertical) : Qt::Vertical;
  d_->plot->axisRect()->setRangeZoom(o);
  d_->plot->axisRect()->setRangeDrag(o);
}

bool PlotWidget::frozen() const {
  return d_->frozen;
}

void PlotWidget::resetView() {
  d_->user_y = false;
  d_->plot->yAxis->setRange(d_->y_lo, d_->y_hi);
}

void PlotWidget::refresh() {
  double newest = -std::numeric_limits<double>::infinity();
  for (const auto& c : d_->curves)
    if (c.series && !c.series->empty()) newest = std::max(newest, c.series->last_time());
  const bool have = std::isfinite(newest);
  const double x_hi = have ? std::max(newest, d_->window_s) : d_->window_s;
  const double x_lo = x_hi - d_->window_s;
  double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
  for (const auto& c : d_->curves) {
    if (!c.series) continue;
    // Only what the window shows (plus one point either side) goes to the plot.
    const auto& pts = c.series->points();
    auto first = std::lower_bound(pts.begin(), pts.end(), x_lo,
                                  [](const auto& p, double x) { return p.first < x; });
    if (first != pts.begin() && !d_->frozen) --first;
    if (d_->frozen) first = pts.begin();
    d_->t.resize(0);
    d_->v.resize(0);
    for (auto it = first; it != pts.end(); ++it) {
      d_->t.push_back(it->first);
      d_->v.push_back(it->second);  // NaN leaves a gap in QCustomPlot's line
      if (std::isfinite(it->second) && c.graph->visible()) {
        y_min = std::min(y_min, it->second);
        y_max = std::max(y_max, it->second);
      }
    }
    c.graph->setData(d_->t, d_->v, true);
  }
  if (!d_->frozen) {
    if (d_->strip) d_->plot->xAxis->setRange(std::max(0.0, x_lo), x_hi);
    // Static curves count with what the fixed x range shows of them.
    for (const auto& c : d_->curves) {
      if (c.series || !c.graph->visible()) continue;
      bool found = false;
      const QCPRange r = c.graph->getValueRange(found, d_->log_y ? QCP::sdPositive : QCP::sdBoth,
                                                d_->plot->xAxis->range());
      if (found) {
        y_min = std::min(y_min, r.lower);
        y_max = std::max(y_max, r.upper);
      }
    }
    if (d_->y_auto && !d_->user_y && y_min <= y_max) {
      if (d_->log_y && y_min > 0.0) {
        // A log axis: the margin as a factor.
        d_->plot->yAxis->setRange(y_min / 1.5, y_max * 1.5);
      } else if (d_->y_floor) {
        const double lo = std::min(*d_->y_floor, y_min);
        const double span = std::max(y_max - lo, d_->y_min_span);
        d_->plot->yAxis->setRange(lo, lo + (1.0 + kYMargin) * span);
      } else {
        const double mid = 0.5 * (y_min + y_max);
        const double span = std::max(y_max - y_min, d_->y_min_span);
        d_->plot->yAxis->setRange(mid - (0.5 + kYMargin) * span, mid + (0.5 + kYMargin) * span);
      }
    } else if (d_->y_auto && !d_->user_y && d_->y_floor) {
      // Nothing to show: from the floor up, not around zero.
      d_->plot->yAxis->setRange(*d_->y_floor,
                                *d_->y_floor + (d_->y_min_span > 0.0 ? d_->y_min_span : 1.0));
    }
  }
  if (!on_screen(this)) {
    d_->stale = true;
    return;
  }
  d_->stale = false;
  d_->plot->replot(QCustomPlot::rpQueuedReplot);
}

void PlotWidget::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  if (d_->stale) {
    d_->stale = false;
    d_->plot->replot(QCustomPlot::rpQueuedReplot);
  }
}

bool PlotWidget::eventFilter(QObject* watched, QEvent* event) {
  // A view behind a dock tab gets no show event when its tab is chosen, only
  // a paint: draw what it missed before the plot paints its buffers.
  if (watched == d_->plot && event->type() == QEvent::Paint && d_->stale) {
    d_->stale = false;
    d_->plot->replot(QCustomPlot::rpQueuedRefresh);
  }
  if (watched == d_->plot && event->type() == QEvent::ToolTip) {
    const QString tip = markerTip(static_cast<QHelpEvent*>(event)->pos());
    if (!tip.isEmpty()) {
      QToolTip::showText(static_cast<QHelpEvent*>(event)->globalPos(), tip, this);
      return true;
    }
  }
  return QWidget::eventFilter(watched, event);
}

QString PlotWidget::markerTip(const QPoint& pos) const {
  for (const auto& [item, label] : d_->marker_tips)
    if (item->selectTest(pos, false) >= 0.0 && item->selectTest(pos, false) < 3.0) return label;
  return {};
}

int PlotWidget::drawCount() const {
  return d_->draws;
}

int PlotWidget::pointCount(int curve) const {
  return d_->curves.at(static_cast<std::size_t>(curve)).graph->dataCount();
}

QString PlotWidget::yLabel() const {
  return d_->plot->yAxis->label();
}

std::vector<double> PlotWidget::curveValues(int curve) const {
  std::vector<double> out;
  const auto data = d_->curves.at(static_cast<std::size_t>(curve)).graph->data();
  for (auto it = data->constBegin(); it != data->constEnd(); ++it) out.push_back(it->value);
  return out;
}

std::vector<QString> PlotWidget::legendNames() const {
  std::vector<QString> out;
  if (!d_->plot->legend->visible()) return out;
  for (int i = 0; i < d_->plot->legend->itemCount(); ++i)
    if (auto* item = qobject_cast<QCPPlottableLegendItem*>(d_->plot->legend->item(i)))
      out.push_back(item->plottable()->name());
  return out;
}

bool PlotWidget::drawnAbove(int upper, int lower) const {
  // QCustomPlot draws the layers bottom to top, each in its children's order.
  const QCPGraph* u = d_->curves.at(static_cast<std::size_t>(upper)).graph;
  const QCPGraph* l = d_->curves.at(static_cast<std::size_t>(lower)).graph;
  if (u->layer() != l->layer()) return u->layer()->index() > l->layer()->index();
  const auto& order = u->layer()->children();
  return order.indexOf(const_cast<QCPGraph*>(u)) > order.indexOf(const_cast<QCPGraph*>(l));
}

std::pair<double, double> PlotWidget::xRange() const {
  return {d_->plot->xAxis->range().lower, d_->plot->xAxis->range().upper};
}

std::pair<double, double> PlotWidget::yRange() const {
  return {d_->plot->yAxis->range().lower, d_->plot->yAxis->range().upper};
}

void PlotWidget::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  adaptXTicks();
  adaptLegend();
}

void PlotWidget::adaptLegend() {
  QCPLegend* legend = d_->plot->legend;
  if (!legend->visible() || legend->itemCount() == 0) return;
  int widest = 1;
  for (int i = 0; i < legend->itemCount(); ++i)
    if (const QCPAbstractLegendItem* item = legend->item(i))  // a wrapped grid has empty cells
      widest = std::max(widest, item->minimumOuterSizeHint().width());
  const int per_row = std::max(1, (width() - 10) / (widest + legend->columnSpacing()));
  if (legend->wrap() != per_row) {
    legend->setWrap(per_row);
    legend->setFillOrder(QCPLegend::foColumnsFirst, true);  // re-flow the items
  }
}

void PlotWidget::adaptXTicks() {
  // A label's width: the wider of the range's ends as the axis prints them,
  // at least four digits (a strip chart's seconds grow). Two labels' widths
  // per tick leave a label's width between neighbours.
  QCPAxis* x = d_->plot->xAxis;
  const QFontMetrics fm(x->tickLabelFont());
  const QCPRange r = x->range();
  const int label_px = std::max({fm.horizontalAdvance(QString::number(r.lower, 'g', 6)),
                                 fm.horizontalAdvance(QString::number(r.upper, 'g', 6)),
                                 fm.horizontalAdvance("0000")});
  // The axis is the widget's width less the y axis' labels (about 5 digits).
  const int axis_px = std::max(1, width() - fm.horizontalAdvance("000000") - 20);
  x->ticker()->setTickCount(std::clamp(axis_px / (2 * label_px), 2, 8));
}

int PlotWidget::xTickLabelGapPx() const {
  d_->plot->replot(QCustomPlot::rpImmediateRefresh);  // the axes laid out at today's size
  const QCPAxis* x = d_->plot->xAxis;
  const QCPRange r = x->range();
  QVector<double> ticks;
  QVector<QString> labels;
  x->ticker()->generate(r, d_->plot->locale(), x->numberFormat().at(0), x->numberPrecision(),
                        ticks, nullptr, &labels);
  const QFontMetrics fm(x->tickLabelFont());
  double prev_right = 0.0;
  bool first = true;
  int gap = std::numeric_limits<int>::max();
  for (int i = 0; i < ticks.size(); ++i) {
    if (ticks[i] < r.lower || ticks[i] > r.upper) continue;
    const double centre = x->coordToPixel(ticks[i]);
    const double half = 0.5 * fm.horizontalAdvance(labels.value(i));
    if (!first) gap = std::min(gap, static_cast<int>(std::floor(centre - half - prev_right)));
    prev_right = centre + half;
    first = false;
  }
  return gap;
}

}  // namespace metrack::ui
