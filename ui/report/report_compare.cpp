#include "ui/report/report_compare.h"

#include <algorithm>

#include <qcustomplot.h>
#include <QBuffer>
#include <QPainter>
#include <QPdfWriter>

#include "core/error.h"
#include "io/output_file.h"
#include "ui/report/report_paint.h"
#include "ui/report/report_renderer.h"
#include "ui/report/report_text.h"

namespace metrack::ui {

namespace {
using namespace report_paint;  // the pages' shared geometry, fonts and plots
using report_text::or_na;
using report_text::qs;
using report_text::readable_utc;

const QRectF kComparePlotOuter(kMarginPt, 520.0, kContentWidthPt, 240.0);

// Visit k of n: the first dashed, the last solid, those between dotted.
Qt::PenStyle visit_style(int k, int n) {
  if (k == n - 1) return Qt::SolidLine;
  return k == 0 ? Qt::DashLine : Qt::DotLine;
}

void draw_curves(QPainter& p, const io::CompareResult& r) {
  QCustomPlot plot;
  const bool flexion = std::any_of(r.curves.begin(), r.curves.end(), [](const auto& c) {
    return c.quantity == "knee flexion";
  });
  const std::string quantity = flexion ? "knee flexion" : "knee-pair distance";
  const double k = flexion ? 1.0 : 100.0;  // m -> cm; degrees as they are
  style_plot(plot, "% of stride", flexion ? "knee flexion (deg)" : "knee-pair distance (cm)");
  QVector<double> x;
  for (int i = 0; i < 101; ++i) x.push_back(i);
  std::vector<QVector<double>> all;
  // The band behind the curves, when the band has one for this quantity.
  if (const gait::CurveBand* band = r.band.band.curve(quantity)) {
    QVector<double> hi, lo;
    for (std::size_t i = 0; i < band->mean.size(); ++i) {
      hi.push_back(band->mean[i] + band->sd[i]);
      lo.push_back(band->mean[i] - band->sd[i]);
    }
    QCPGraph* upper = plot.addGraph();
    QCPGraph* lower = plot.addGraph();
    upper->setData(x, hi, true);
    lower->setData(x, lo, true);
    upper->setPen(Qt::NoPen);
    lower->setPen(Qt::NoPen);
    upper->setBrush(QColor(120, 120, 120, 60));
    upper->setChannelFillGraph(lower);
    upper->setName(QString("band: %1").arg(qs(r.band.band.name)));
    lower->removeFromLegend();
    all.push_back(hi);
    all.push_back(lo);
  }
  const int n = static_cast<int>(r.visits.size());
  bool any = false;
  for (const io::CompareCurve& c : r.curves) {
    if (c.quantity != quantity) continue;
    const QVector<double> mean = to_vector(c.mean, k);
    if (std::none_of(mean.begin(), mean.end(), [](double v) { return std::isfinite(v); }))
      continue;
    QCPGraph* g = plot.addGraph();
    g->setData(x, mean, true);
    g->setPen(QPen(leg_color(c.leg), 1.4, visit_style(c.visit, n)));
    g->setName(QString("visit %1, %2 (%3 strides)").arg(c.visit + 1).arg(qs(c.leg)).arg(c.strides));
    all.push_back(mean);
    any = true;
  }
  plot.axisRect()->insetLayout()->setInsetAlignment(0, Qt::AlignBottom | Qt::AlignHCenter);
  plot.xAxis->setRange(0, 100);
  QSharedPointer<QCPAxisTickerFixed> ticker(new QCPAxisTickerFixed);
  ticker->setTickStep(10);
  plot.xAxis->setTicker(ticker);
  const auto [lo, hi] = y_range(all, 1.0);
  plot.yAxis->setRange(lo, hi);
  if (!any) plot.legend->setVisible(false);
  draw_plot(p, plot, kComparePlotOuter);
}

void draw_page(QPainter& p, const io::CompareResult& r, int page, int pages) {
  const Sheet sheet(p);
  sheet.text(QRectF(kMarginPt, 36, kContentWidthPt, 24), "Visits compared", 17.0,
             Qt::AlignLeft | Qt::AlignVCenter, true);
  sheet.text(QRectF(kMarginPt, 36, kContentWidthPt, 12),
             QString("subject %1 \u00b7 rig %2").arg(or_na(r.subject), or_na(r.rig_id)), kSmallPt,
             Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  sheet.text(QRectF(kMarginPt, 48, kContentWidthPt, 12), qs(r.rig_fingerprint), kSmallPt,
             Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  sheet.rule(64, kMarginPt, kA4WidthPt - kMarginPt, QColor(60, 72, 96), 1.2);

  double y = 72;
  for (std::size_t k = 0; k < r.visits.size(); ++k) {
    const io::CompareVisit& v = r.visits[k];
    sheet.fitted(QRectF(kMarginPt, y, kContentWidthPt, 12),
                 QString("Visit %1: %2 \u00b7 %3 \u00b7 %4 \u00b7 %5 + %6 strides")
                     .arg(k + 1)
                     .arg(readable_utc(v.start_time_utc), or_na(v.task), or_na(v.session_name))
                     .arg(v.gait.report.leg(gait::Leg::kLeft).strides.size())
                     .arg(v.gait.report.leg(gait::Leg::kRight).strides.size()),
                 kBodyPt, 6.0, Qt::AlignLeft | Qt::AlignVCenter, k + 1 == r.visits.size());
    y += 12.5;
    if (y > 140) break;  // more visits than the page has room for: the JSON lists all
  }
  y += 8;

  sheet.section(y, "Gait parameters per visit");
  sheet.text(QRectF(kMarginPt, y, kContentWidthPt, 15),
             "as metrack compare prints them; differences from visit 1", kSmallPt,
             Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  y += 19;
  const io::CompareTable& t = r.table;
  const std::size_t cols = t.header.size();
  std::vector<double> natural(cols, 0.0);
  for (std::size_t c = 0; c < cols; ++c) natural[c] = sheet.width(qs(t.header[c]), kBodyPt, true);
  for (const auto& row : t.rows)
    for (std::size_t c = 0; c < cols && c < row.size(); ++c)
      natural[c] = std::max(natural[c], sheet.width(qs(row[c]), kBodyPt));
  constexpr double kPad = 7.0;
  double sum = 0;
  for (const double w : natural) sum += w;
  const double room = kContentWidthPt - static_cast<double>(cols) * kPad;
  const double size = std::clamp(std::floor(kBodyPt * std::min(1.0, room / sum) * 4) / 4, 5.5,
                                 kBodyPt);
  const double spare = std::max(0.0, room - sum * size / kBodyPt);
  std::vector<double> cw(cols);
  for (std::size_t c = 0; c < cols; ++c)
    cw[c] = natural[c] * size / kBodyPt + kPad + (c >= 3 ? spare / double(cols - 3) : 0.0);
  const double bottom = kComparePlotOuter.top() - 64;
  const double row_h =
      std::clamp((bottom - y) / static_cast<double>(t.rows.size() + 1), 8.0, 12.5);
  const auto draw_row = [&](const std::vector<std::string>& cells, bool head) {
    double cx = kMarginPt;
    for (std::size_t c = 0; c < cols && c < cells.size(); ++c) {
      const QString text = qs(cells[c]);
      const bool marked = text.contains("band)") || text.contains("(> MDC)");
      sheet.fitted(QRectF(cx + kPad / 2, y, cw[c] - kPad, row_h), text, size, 5.0,
                   (c >= 3 ? Qt::AlignRight : Qt::AlignLeft) | Qt::AlignVCenter, head || marked,
                   marked ? kWarn : (c == 1 || c == 2 ? kMuted : kInk));
      cx += cw[c];
    }
  };
  sheet.box(QRectF(kMarginPt, y, kContentWidthPt, row_h), kHeadFill, QColor());
  draw_row(t.header, true);
  y += row_h;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    if (i % 2 == 1) sheet.box(QRectF(kMarginPt, y, kContentWidthPt, row_h), kStripe, QColor());
    draw_row(t.rows[i], false);
    y += row_h;
  }
  sheet.rule(y);
  y += 3;
  bool any_mdc = false;
  for (const io::CompareRow& row : r.rows) any_mdc = any_mdc || row.mdc.has_value();
  QString notes =
      QString("Band \u201c%1\u201d: %2; mean \u00b1 1 SD, values outside are marked (below / "
              "above band). ")
          .arg(qs(r.band.band.name), qs(r.band.band.title));
  notes += any_mdc ? QStringLiteral("A difference larger than the parameter's minimal detectable "
                                    "change (MDC, with its source in metrack compare's output) "
                                    "is marked > MDC. ")
                   : QStringLiteral("No MDC: the band states no minimal detectable change for "
                                    "these parameters, so no difference is called real. ");
  notes += "Distances in cm.";
  sheet.paragraph(kMarginPt, y, kContentWidthPt, notes, kSmallPt, kMuted);

  const double cy = kComparePlotOuter.top() - 20;
  const bool flexion = std::any_of(r.curves.begin(), r.curves.end(), [](const auto& c) {
    return c.quantity == "knee flexion";
  });
  sheet.section(cy, flexion ? "Knee flexion over the stride, per visit"
                            : "Knee-pair distance over the stride, per visit");
  sheet.text(QRectF(kMarginPt, cy, kContentWidthPt, 15),
             "left red, right blue; visit 1 dashed, the last visit solid", kSmallPt,
             Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  draw_curves(p, r);
  sheet.paragraph(kMarginPt, kComparePlotOuter.bottom() + 2, kContentWidthPt,
                  flexion ? QStringLiteral("Mean over each visit's strides; shaded: the band.")
                          : QStringLiteral("Mean over each visit's strides. The knee-pair "
                                           "distance is a proxy without a normative band; knee "
                                           "flexion curves take its place where a static trial "
                                           "gives them."),
                  kSmallPt, kMuted);
  sheet.rule(kFooterRulePt);
  const QRectF line(kMarginPt, kFooterRulePt + 4, kContentWidthPt, 11);
  sheet.text(line, "metrack \u00b7 visits compared", kSmallPt, Qt::AlignLeft | Qt::AlignVCenter,
             false, kMuted);
  sheet.text(line, QString("page %1 of %2").arg(page + 1).arg(pages), kSmallPt,
             Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
}

}  // namespace

int compare_report_page_count(const io::ClinicianReport& latest) {
  return 1 + report_page_count(latest);
}

void paint_compare_page(QPainter& painter, const QRectF& page_rect,
                        const io::CompareResult& compare, int page, int pages) {
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing, true);
  painter.setRenderHint(QPainter::TextAntialiasing, true);
  painter.translate(page_rect.topLeft());
  painter.scale(page_rect.width() / kA4WidthPt, page_rect.height() / kA4HeightPt);
  draw_page(painter, compare, page, pages);
  painter.restore();
}

QImage render_compare_page(const io::CompareResult& compare, int width_px) {
  const int w = std::max(1, width_px);
  const int h = static_cast<int>(std::lround(w * kA4HeightPt / kA4WidthPt));
  QImage image(w, h, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter painter(&image);
  paint_compare_page(painter, QRectF(0, 0, w, h), compare);
  painter.end();
  return image;
}

void write_compare_pdf(const io::CompareResult& compare, const io::ClinicianReport& latest,
                       const std::string& path, bool force,
                       const std::vector<std::string>& inputs) {
  if (path.empty()) throw Error("comparison report: no output file given");
  std::vector<std::string> all_inputs = inputs;
  for (const io::CompareVisit& v : compare.visits) all_inputs.push_back(v.session_path);
  check_report_output(path, all_inputs, force);
  io::OutputFile out(path, all_inputs, force, io::FileKind::kAny, "comparison report");
  QBuffer buffer;
  buffer.open(QIODevice::WriteOnly);
  {
    QPdfWriter writer(&buffer);
    writer.setPageSize(QPageSize(QPageSize::A4));
    writer.setPageOrientation(QPageLayout::Portrait);
    writer.setPageMargins(QMarginsF(0, 0, 0, 0), QPageLayout::Point);
    writer.setResolution(300);
    writer.setTitle(QString("Visits compared: %1").arg(or_na(compare.subject)));
    writer.setCreator("metrack " + qs(latest.report_version));
    QPainter painter;
    if (!painter.begin(&writer)) throw Error(path + ": the PDF writer did not start");
    const QRectF page(0, 0, writer.width(), writer.height());
    const int pages = compare_report_page_count(latest);
    paint_compare_page(painter, page, compare, 0, pages);
    for (int i = 0; i + 1 < pages; ++i) {
      writer.newPage();
      paint_report_page(painter, page, latest, i);
    }
    painter.end();
  }
  buffer.close();
  io::write_text(out, buffer.data().toStdString());
  out.commit();
}

}  // namespace metrack::ui
