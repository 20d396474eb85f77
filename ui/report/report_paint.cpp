#include "ui/report/report_paint.h"

#include <limits>

#include <qcustomplot.h>
#include <QPicture>

namespace metrack::ui::report_paint {

// ---- plots ----------------------------------------------------------------

// A QCustomPlot set up for print: white, thin grey grid, page fonts, fixed
// margins so the data area is where report_curve_plot_rect() says.
void style_plot(QCustomPlot& plot, const QString& x_label, const QString& y_label) {
  plot.setBackground(Qt::white);
  plot.setAntialiasedElements(QCP::aeAll);
  plot.axisRect()->setAutoMargins(QCP::msNone);
  plot.axisRect()->setMargins(kPlotMargins);
  for (QCPAxis* axis : {plot.xAxis, plot.yAxis}) {
    axis->setTickLabelFont(plot_font(8));
    axis->setLabelFont(plot_font(9));
    axis->setBasePen(QPen(kInk, 0.7));
    axis->setTickPen(QPen(kInk, 0.7));
    axis->setSubTickPen(QPen(kInk, 0.5));
    axis->setTickLengthIn(0);
    axis->setTickLengthOut(3);
    axis->setSubTickLengthIn(0);
    axis->setSubTickLengthOut(1.5);
    axis->setTickLabelColor(kInk);
    axis->setLabelColor(kInk);
    axis->setLabelPadding(3);
    axis->setTickLabelPadding(2);
    axis->grid()->setPen(QPen(QColor(222, 224, 228), 0.5));
    axis->grid()->setZeroLinePen(Qt::NoPen);
    axis->grid()->setSubGridVisible(false);
  }
  plot.xAxis->setLabel(x_label);
  plot.yAxis->setLabel(y_label);
  // A frame on the top and right too, without ticks.
  for (QCPAxis* axis : {plot.xAxis2, plot.yAxis2}) {
    axis->setVisible(true);
    axis->setTicks(false);
    axis->setTickLabels(false);
    axis->setBasePen(QPen(kInk, 0.7));
  }
  plot.legend->setVisible(true);
  plot.legend->setFont(plot_font(8));
  plot.legend->setBrush(QColor(255, 255, 255, 225));
  plot.legend->setBorderPen(QPen(kRule, 0.5));
  plot.legend->setIconSize(18, 8);
  plot.legend->setRowSpacing(0);
  plot.legend->setMargins(QMargins(5, 3, 6, 3));
  plot.axisRect()->insetLayout()->setInsetAlignment(0, Qt::AlignTop | Qt::AlignRight);
  plot.axisRect()->insetLayout()->setMargins(QMargins(6, 6, 6, 6));
}

// The plot drawn into `outer` (points) of the page as vector graphics and
// text. QCustomPlot::toPainter() needs a QCPPainter, which cannot share the
// page's QPainter (one painter per device, and ending the PDF's painter
// would end the document), so the plot is recorded into a QPicture with a
// QCPPainter and the picture is played onto the page: still vectors and
// text in the PDF. QPicture plays back scaled by the device's resolution
// over its own (300/96 on the PDF writer); that factor is undone here so the
// plot lands in points like everything else.
void draw_plot(QPainter& p, QCustomPlot& plot, const QRectF& outer) {
  QPicture picture;
  {
    QCPPainter cp(&picture);
    cp.setMode(QCPPainter::pmVectorized);
    cp.setMode(QCPPainter::pmNoCaching);
    plot.toPainter(&cp, static_cast<int>(std::lround(outer.width())),
                   static_cast<int>(std::lround(outer.height())));
  }
  p.save();
  p.translate(outer.topLeft());
  if (p.device()) {
    p.scale(static_cast<double>(picture.logicalDpiX()) / p.device()->logicalDpiX(),
            static_cast<double>(picture.logicalDpiY()) / p.device()->logicalDpiY());
  }
  p.drawPicture(QPointF(0, 0), picture);
  p.restore();
}

QVector<double> to_vector(const std::vector<double>& v, double k) {
  QVector<double> out;
  out.reserve(static_cast<qsizetype>(v.size()));
  for (const double x : v) out.push_back(k * x);
  return out;
}

// The y range of the finite values of `series` (cm), widened by 8 % and to
// at least `min_span`; {0, 1} when none is finite.
std::pair<double, double> y_range(const std::vector<QVector<double>>& series, double min_span) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : series)
    for (const double v : s)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(lo <= hi)) return {0.0, 1.0};
  const double span = std::max(hi - lo, min_span);
  const double mid = 0.5 * (lo + hi);
  return {mid - 0.58 * span, mid + 0.58 * span};
}

const QColor& leg_color(const std::string& leg) {
  return leg == "left" ? kLeftColor : kRightColor;
}

}  // namespace metrack::ui::report_paint
