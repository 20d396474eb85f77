#include "ui/plots/plot_widget.h"

#include <cmath>
#include <vector>

#include <QVBoxLayout>
#include <qcustomplot.h>

#include "ui/plots/series_buffer.h"

namespace metrack::ui {

struct PlotWidget::Impl {
  QCustomPlot* plot = nullptr;
  std::vector<const SeriesBuffer*> series;
  double window_s = 10.0;
};

PlotWidget::PlotWidget(QWidget* parent) : QWidget(parent), d_(std::make_unique<Impl>()) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  d_->plot = new QCustomPlot(this);
  d_->plot->setNoAntialiasingOnDrag(true);
  d_->plot->xAxis->setLabel("time (s)");
  d_->plot->axisRect()->setAutoMargins(QCP::msLeft | QCP::msBottom);
  d_->plot->axisRect()->setMargins(QMargins(0, 6, 6, 0));
  QFont tick = font();
  tick.setPointSizeF(tick.pointSizeF() * 0.85);
  d_->plot->xAxis->setTickLabelFont(tick);
  d_->plot->yAxis->setTickLabelFont(tick);
  d_->plot->xAxis->setLabelFont(tick);
  d_->plot->yAxis->setLabelFont(tick);
  layout->addWidget(d_->plot);
}

PlotWidget::~PlotWidget() = default;

int PlotWidget::addCurve(const SeriesBuffer* series, const QColor& color, const QString& name,
                         bool dashed) {
  QCPGraph* g = d_->plot->addGraph();
  QPen pen(color);
  pen.setWidthF(dashed ? 1.2 : 1.6);
  if (dashed) pen.setStyle(Qt::DashLine);
  g->setPen(pen);
  g->setName(name);
  g->setAdaptiveSampling(true);
  d_->series.push_back(series);
  return static_cast<int>(d_->series.size()) - 1;
}

void PlotWidget::setYLabel(const QString& label) { d_->plot->yAxis->setLabel(label); }
void PlotWidget::setXWindow(double seconds) { d_->window_s = seconds; }
void PlotWidget::setYRange(double lo, double hi) { d_->plot->yAxis->setRange(lo, hi); }

void PlotWidget::refresh() {
  double newest = 0.0;
  for (std::size_t i = 0; i < d_->series.size(); ++i) {
    QVector<double> t, v;
    const auto& pts = d_->series[i]->points();
    t.reserve(static_cast<int>(pts.size()));
    v.reserve(static_cast<int>(pts.size()));
    for (const auto& [x, y] : pts) {
      t.push_back(x);
      v.push_back(y);  // NaN leaves a gap in QCustomPlot's line
    }
    if (!pts.empty()) newest = std::max(newest, pts.back().first);
    d_->plot->graph(static_cast<int>(i))->setData(t, v, true);
  }
  d_->plot->xAxis->setRange(std::max(0.0, newest - d_->window_s), std::max(newest, d_->window_s));
  d_->plot->replot(QCustomPlot::rpQueuedReplot);
}

int PlotWidget::pointCount(int curve) const {
  return d_->plot->graph(curve)->dataCount();
}

}  // namespace metrack::ui
