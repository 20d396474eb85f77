#pragma once
// What the report's pages share (ui/report only): page geometry, fonts on a
// grid, colours, the Sheet that draws text in points, and the plot helpers
// (QCustomPlot styled for print, drawn as vectors onto the page). The
// clinician report (report_renderer.cpp) and the comparison page
// (report_compare.cpp) draw with them.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <QColor>
#include <QFont>
#include <QFontMetricsF>
#include <QMargins>
#include <QPainter>
#include <QRectF>
#include <QString>
#include <QVector>

#include "ui/report/report_renderer.h"

class QCustomPlot;

namespace metrack::ui::report_paint {

// ---- page geometry, in points (A4: 595 x 842) ------------------------------
constexpr double kMarginPt = 42.0;  // ~15 mm left and right, room for a punch
constexpr double kContentWidthPt = kA4WidthPt - 2 * kMarginPt;
constexpr double kFooterRulePt = kA4HeightPt - 38.0;
// Fixed plot margins (QCustomPlot's auto margins would move the data area
// with the tick labels' widths): left fits a label like "27.5" and the y label.
const QMargins kPlotMargins(48, 8, 12, 32);

// Fonts are set in pixels on a grid of 1/kFontGrid pt, then drawn under a
// 1/kFontGrid scale: point sizes of QFont would be resolved against the
// device's resolution (300 dpi PDF, 96 dpi image) and come out at different
// sizes on the two, while pixel sizes follow the painter's transform. The
// grid gives quarter-point sizes (QFont pixel sizes are whole numbers).
constexpr double kFontGrid = 4.0;

// Gait-report convention: left red, right blue. Saturated enough that the
// line's core pixels stay clearly red or blue after antialiasing.
inline const QColor kLeftColor(214, 39, 40);
inline const QColor kRightColor(31, 78, 200);
inline const QColor kInk(25, 25, 25);
inline const QColor kMuted(105, 105, 105);
inline const QColor kRule(175, 180, 188);
inline const QColor kBoxFill(245, 247, 250);
inline const QColor kHeadFill(228, 233, 241);
inline const QColor kStripe(247, 248, 250);
inline const QColor kWarn(170, 60, 0);

constexpr double kBodyPt = 8.5;
constexpr double kSmallPt = 7.5;

inline QFont report_font(double size_pt, bool bold = false) {
  QFont f;
  f.setFamilies({"DejaVu Sans", "Liberation Sans", "Arial", "Helvetica"});
  f.setStyleHint(QFont::SansSerif);
  f.setPixelSize(std::max(1, static_cast<int>(std::lround(size_pt * kFontGrid))));
  f.setBold(bold);
  return f;
}

// A font for QCustomPlot, which draws in the page's points directly.
inline QFont plot_font(int size_pt, bool bold = false) {
  QFont f = report_font(1.0, bold);
  f.setPixelSize(size_pt);
  return f;
}

inline QString fixed(double v, int decimals) {
  return std::isfinite(v) ? QString::number(v, 'f', decimals) : QStringLiteral("n/a");
}

// Draws on one page in points. Every text goes through here (the font grid).
class Sheet {
 public:
  explicit Sheet(QPainter& p) : p_(p) {}

  void text(const QRectF& r, const QString& s, double size_pt,
            int flags = Qt::AlignLeft | Qt::AlignVCenter, bool bold = false,
            const QColor& color = kInk) const {
    p_.save();
    p_.scale(1.0 / kFontGrid, 1.0 / kFontGrid);
    p_.setFont(report_font(size_pt, bold));
    p_.setPen(color);
    p_.drawText(grid(r), flags, s);
    p_.restore();
  }
  // As text(), shrunk (down to min_pt) until it fits the rectangle's width;
  // then elided in the middle if it still does not.
  void fitted(const QRectF& r, const QString& s, double size_pt, double min_pt, int flags,
              bool bold = false, const QColor& color = kInk) const {
    double size = size_pt;
    const double w = width(s, size_pt, bold);
    if (w > r.width()) {
      // Onto the font grid (pixel sizes are whole), then down a step at a
      // time: rounding may have made it a little wider than the estimate.
      size = std::max(min_pt, std::floor(size_pt * r.width() / w * kFontGrid) / kFontGrid);
      while (size > min_pt && width(s, size, bold) > r.width()) size -= 1.0 / kFontGrid;
    }
    QString shown = s;
    if (width(s, size, bold) > r.width())
      shown = QFontMetricsF(report_font(size, bold))
                  .elidedText(s, Qt::ElideMiddle, r.width() * kFontGrid);
    text(r, shown, size, flags, bold, color);
  }
  double width(const QString& s, double size_pt, bool bold = false) const {
    return QFontMetricsF(report_font(size_pt, bold)).horizontalAdvance(s) / kFontGrid;
  }
  // Height of `s` wrapped into `width_pt`.
  double wrapped_height(const QString& s, double width_pt, double size_pt) const {
    const QRectF r = QFontMetricsF(report_font(size_pt))
                         .boundingRect(QRectF(0, 0, width_pt * kFontGrid, 1e6),
                                       Qt::TextWordWrap | Qt::AlignLeft, s);
    return r.height() / kFontGrid;
  }
  // A wrapped paragraph at (x, y); returns the y below it.
  double paragraph(double x, double y, double width_pt, const QString& s, double size_pt,
                   const QColor& color = kInk) const {
    const double h = wrapped_height(s, width_pt, size_pt);
    text(QRectF(x, y, width_pt, h + 1), s, size_pt, Qt::TextWordWrap | Qt::AlignLeft | Qt::AlignTop,
         false, color);
    return y + h;
  }
  void rule(double y, double x0 = kMarginPt, double x1 = kA4WidthPt - kMarginPt,
            const QColor& color = kRule, double width_pt = 0.6) const {
    p_.setPen(QPen(color, width_pt));
    p_.drawLine(QPointF(x0, y), QPointF(x1, y));
  }
  void box(const QRectF& r, const QColor& fill, const QColor& border = kRule) const {
    p_.setPen(border.isValid() ? QPen(border, 0.6) : QPen(Qt::NoPen));
    p_.setBrush(fill);
    p_.drawRect(r);
    p_.setBrush(Qt::NoBrush);
  }
  // Section title with a short coloured bar before it.
  void section(double y, const QString& title) const {
    p_.fillRect(QRectF(kMarginPt, y + 2, 3, 11), QColor(60, 72, 96));
    text(QRectF(kMarginPt + 8, y, kContentWidthPt - 8, 15), title, 10.5,
         Qt::AlignLeft | Qt::AlignVCenter, true);
  }
  QPainter& painter() const { return p_; }

 private:
  static QRectF grid(const QRectF& r) {
    return {r.x() * kFontGrid, r.y() * kFontGrid, r.width() * kFontGrid, r.height() * kFontGrid};
  }
  QPainter& p_;
};

// ---- plots ----------------------------------------------------------------

// A QCustomPlot set up for print: white, thin grey grid, page fonts, fixed
// margins (kPlotMargins) so the data area is where the page says.
void style_plot(QCustomPlot& plot, const QString& x_label, const QString& y_label);

// The plot drawn into `outer` (points) of the page as vector graphics and
// text (report_paint.cpp says how).
void draw_plot(QPainter& p, QCustomPlot& plot, const QRectF& outer);

QVector<double> to_vector(const std::vector<double>& v, double k = 1.0);

// The y range of the finite values of `series`, widened by 8 % and to at
// least `min_span`; {0, 1} when none is finite.
std::pair<double, double> y_range(const std::vector<QVector<double>>& series, double min_span);

// Gait-report convention: "left" red, otherwise blue.
const QColor& leg_color(const std::string& leg);

}  // namespace metrack::ui::report_paint
