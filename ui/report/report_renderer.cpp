#include "ui/report/report_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <qcustomplot.h>
#include <QFontMetricsF>
#include <QPainter>
#include <QPicture>

#include "core/error.h"
#include "ui/report/report_paint.h"
#include "ui/report/report_text.h"

namespace metrack::ui {

namespace {
using report_text::or_na;
using report_text::qs;
using report_text::readable_utc;

using io::ClinicianReport;

using namespace report_paint;  // the pages' shared geometry, fonts and plots

// The stride-curve plot sits at a fixed place on page 1 (whatever the table
// above holds), so that report_curve_plot_rect() can say where without a report.
const QRectF kCurvePlotOuter(kMarginPt, 492.0, kContentWidthPt, 272.0);
const QRectF kTracePlotOuter(kMarginPt, 94.0, kContentWidthPt, 262.0);

// One leg's mean +- SD over its strides, in the plot's unit.
struct BandCurve {
  std::string leg;
  QString name;
  std::vector<double> mean, sd;
};

// The main figure: the knee flexion curves when the report has a static
// trial (degrees), else the knee-pair distance curves (cm).
void draw_curve_plot(QPainter& p, const ClinicianReport& r) {
  const bool angles = !r.knee_flexion.empty();
  std::vector<BandCurve> curves;
  if (angles) {
    for (const io::ReportAngleCurve& c : r.knee_flexion)
      curves.push_back({c.leg,
                        QString("%1 knee flexion: mean \u00b1 SD, %2 strides")
                            .arg(qs(c.leg))
                            .arg(c.strides),
                        c.mean_deg, c.sd_deg});
  } else {
    for (const io::ReportCurve& c : r.curves) {
      BandCurve b{c.leg,
                  QString("%1 knee %2: mean \u00b1 SD, %3 strides")
                      .arg(qs(c.leg), qs(c.pair))
                      .arg(c.strides),
                  c.mean_m, c.sd_m};
      for (double& v : b.mean) v *= 100.0;  // cm
      for (double& v : b.sd) v *= 100.0;
      curves.push_back(std::move(b));
    }
  }
  QCustomPlot plot;
  style_plot(plot, "% of stride", angles ? "knee flexion (deg)" : "knee-pair distance (cm)");
  QVector<double> x;
  for (int k = 0; k < 101; ++k) x.push_back(k);
  std::vector<QVector<double>> all;
  // The bands first, both, then the means over them: QCustomPlot draws in
  // the order graphs are added, and a band over the other leg's mean would
  // tint it.
  std::vector<std::pair<const BandCurve*, QVector<double>>> means;
  for (const BandCurve& c : curves) {
    const QVector<double> mean = to_vector(c.mean);
    if (mean.size() != x.size() ||
        std::none_of(mean.begin(), mean.end(), [](double v) { return std::isfinite(v); }))
      continue;
    QVector<double> hi = mean, lo = mean;
    for (qsizetype k = 0; k < mean.size(); ++k) {
      const double sd = k < static_cast<qsizetype>(c.sd.size()) ? c.sd[k] : NAN;
      hi[k] = mean[k] + (std::isfinite(sd) ? sd : 0.0);
      lo[k] = mean[k] - (std::isfinite(sd) ? sd : 0.0);
    }
    QColor fill = leg_color(c.leg);
    fill.setAlpha(48);
    QCPGraph* upper = plot.addGraph();
    QCPGraph* lower = plot.addGraph();
    upper->setData(x, hi, true);
    lower->setData(x, lo, true);
    upper->setPen(Qt::NoPen);
    lower->setPen(Qt::NoPen);
    upper->setBrush(fill);
    upper->setChannelFillGraph(lower);
    upper->removeFromLegend();
    lower->removeFromLegend();
    all.push_back(hi);
    all.push_back(lo);
    means.push_back({&c, mean});
  }
  for (const auto& [c, mean] : means) {
    QCPGraph* g = plot.addGraph();
    g->setData(x, mean, true);
    g->setPen(QPen(leg_color(c->leg), 1.6));
    g->setName(c->name);
  }
  if (means.empty()) plot.legend->setVisible(false);
  // A knee pair's curve is high mid-stride and dips at 0 % and 100 % (the
  // stride events): the bottom centre is where it leaves room. Knee flexion
  // peaks in swing (about 70 %) and is low in stance: the top left.
  plot.axisRect()->insetLayout()->setInsetAlignment(
      0, angles ? (Qt::AlignTop | Qt::AlignLeft) : (Qt::AlignBottom | Qt::AlignHCenter));
  plot.xAxis->setRange(0, 100);
  QSharedPointer<QCPAxisTickerFixed> ticker(new QCPAxisTickerFixed);
  ticker->setTickStep(10);
  plot.xAxis->setTicker(ticker);
  const auto [lo, hi] = y_range(all, angles ? 10.0 : 1.0);
  // Room above the flexion curves for the legend.
  plot.yAxis->setRange(lo, angles ? hi + 0.25 * (hi - lo) : hi);
  draw_plot(p, plot, kCurvePlotOuter);
  if (means.empty()) {
    Sheet sheet(p);
    sheet.text(report_curve_plot_rect(QRectF(0, 0, kA4WidthPt, kA4HeightPt)),
               "no complete stride: no curves", kBodyPt, Qt::AlignCenter, false, kMuted);
  }
}

void draw_trace_plot(QPainter& p, const ClinicianReport& r) {
  QCustomPlot plot;
  style_plot(plot, "session time (s)", "distance (cm)");
  std::vector<QVector<double>> all;
  for (const io::ReportTrace& t : r.traces) {
    QCPGraph* g = plot.addGraph();
    // NaN = n/a: QCustomPlot leaves a gap in the line there.
    const QVector<double> d = to_vector(t.distance_m, 100.0);
    g->setData(to_vector(t.time_s), d, true);
    g->setPen(QPen(leg_color(t.leg), 1.2));
    g->setName(QString("%1 knee %2").arg(qs(t.leg), qs(t.pair)));
    all.push_back(d);
  }
  // Stride events: thin dashed lines in the leg's colour.
  for (const io::ReportEvent& e : r.trace_strides) {
    auto* line = new QCPItemStraightLine(&plot);
    QColor c = e.label == "stride left" ? kLeftColor : kRightColor;
    c.setAlpha(150);
    line->setPen(QPen(c, 0.6, Qt::DashLine));
    line->point1->setCoords(e.time_s, 0);
    line->point2->setCoords(e.time_s, 1);
  }
  plot.xAxis->setRange(r.trace_from_s, std::max(r.trace_to_s, r.trace_from_s + 1e-3));
  const auto [lo, hi] = y_range(all, 2.0);
  plot.yAxis->setRange(lo, hi);
  // The legend would hide the curves' upper part: leave room above them.
  plot.yAxis->setRange(lo, hi + 0.22 * (hi - lo));
  draw_plot(p, plot, kTracePlotOuter);
}

// ---- page 1 -----------------------------------------------------------------

void draw_footer(const Sheet& sheet, const ClinicianReport& r, int page, int pages) {
  sheet.rule(kFooterRulePt);
  const QRectF line(kMarginPt, kFooterRulePt + 4, kContentWidthPt, 11);
  sheet.fitted(QRectF(line.x(), line.y(), line.width() - 70, line.height()),
               QString("metrack %1 \u00b7 clinician gait report \u00b7 %2")
                   .arg(qs(r.report_version), or_na(r.session_name)),
               kSmallPt, 6.0, Qt::AlignLeft | Qt::AlignVCenter, false, kMuted);
  sheet.text(line, QString("page %1 of %2").arg(page + 1).arg(pages), kSmallPt,
             Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
}

// Label: value rows of the header, in two columns.
void draw_field(const Sheet& sheet, double x, double y, double label_w, double value_w,
                const QString& label, const QString& value) {
  sheet.text(QRectF(x, y, label_w, 13), label, kBodyPt, Qt::AlignLeft | Qt::AlignVCenter, false,
             kMuted);
  sheet.fitted(QRectF(x + label_w, y, value_w, 13), value, kBodyPt, 6.5,
               Qt::AlignLeft | Qt::AlignVCenter);
}

void draw_page_1(QPainter& p, const ClinicianReport& r, int pages) {
  const Sheet sheet(p);
  // Title.
  sheet.text(QRectF(kMarginPt, 36, kContentWidthPt, 24), "Gait analysis report", 17.0,
             Qt::AlignLeft | Qt::AlignVCenter, true);
  sheet.text(QRectF(kMarginPt, 36, kContentWidthPt, 12),
             "magnetoelectric distance tracking, treadmill gait", kSmallPt,
             Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  sheet.text(
      QRectF(kMarginPt, 48, kContentWidthPt, 12),
      QString("metrack %1 \u00b7 made %2").arg(qs(r.report_version), readable_utc(r.generated_utc)),
      kSmallPt, Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  sheet.rule(64, kMarginPt, kA4WidthPt - kMarginPt, QColor(60, 72, 96), 1.2);

  // Header: who, when, what, with which rig.
  constexpr double kRowPt = 13.5;
  const double x0 = kMarginPt, x1 = kMarginPt + 0.5 * kContentWidthPt + 6;
  const double label_w = 60, value_w0 = x1 - x0 - label_w - 10,
               value_w1 = kA4WidthPt - kMarginPt - x1 - 70;
  double y = 71;
  const QString speed =
      r.speed == "n/a"
          ? QStringLiteral("n/a")
          : qs(r.speed) + (r.speed_origin.empty() ? "" : " (" + qs(r.speed_origin) + ")");
  const QString range = QString("%1 to %2 s (%3 s), %4 frames")
                            .arg(fixed(r.from_s, 2), fixed(r.to_s, 2), fixed(r.to_s - r.from_s, 1))
                            .arg(r.frames);
  const std::array<std::pair<QString, QString>, 6> left = {{
      {"Subject", or_na(r.subject)},
      {"Date", readable_utc(r.start_time_utc)},
      {"Task", or_na(r.task)},
      {"Speed", speed},
      {"Operator", or_na(r.operator_name)},
      {"Session", or_na(r.session_name)},
  }};
  const QString calibration = r.calibrated
                                  ? qs(r.calibration_id + " (" + r.calibration_method + ")")
                                  : QStringLiteral("none (uncalibrated distances)");
  const std::array<std::pair<QString, QString>, 6> right = {{
      {"Rig", or_na(r.rig_id)},
      {"Rig fingerprint", or_na(r.rig_fingerprint)},
      {"Calibration", calibration},
      {"Range", range},
      {"Source", or_na(r.source)},
      {"Recorded with", r.recorded_with.empty() ? "n/a" : "metrack " + qs(r.recorded_with)},
  }};
  for (std::size_t i = 0; i < left.size(); ++i) {
    draw_field(sheet, x0, y + kRowPt * static_cast<double>(i), label_w, value_w0, left[i].first,
               left[i].second);
    draw_field(sheet, x1, y + kRowPt * static_cast<double>(i), label_w + 10, value_w1 + 60,
               right[i].first, right[i].second);
  }
  y += kRowPt * 6 + 8;

  // Data quality box.
  const QRectF qbox(kMarginPt, y, kContentWidthPt, 82);
  sheet.box(qbox, kBoxFill);
  sheet.text(QRectF(qbox.x() + 8, y + 4, 200, 14), "Data quality", 9.5,
             Qt::AlignLeft | Qt::AlignVCenter, true);
  const double qx = qbox.x() + 8, qw = (qbox.width() - 16) / 4.0;
  const std::array<std::pair<QString, QString>, 4> figures = {{
      {"valid estimates, all pairs", fixed(r.valid_percent_all, 1) + " %"},
      {"dropped frames", QString::number(r.dropped_frames)},
      {"coil alarms", QString::number(r.coil_alarms)},
      {"recording",
       r.closed_cleanly ? QStringLiteral("closed cleanly") : QStringLiteral("not closed cleanly")},
  }};
  const std::array<QString, 4> details = {
      QString("%1 pairs × %2 frames").arg(r.quality.size()).arg(r.frames),
      QStringLiteral("frames without samples"),
      QString("%1 frames with a silent coil%2")
          .arg(r.coil_silent_frames)
          .arg(r.alarm_events.empty() ? QString()
                                      : QString(", %1 alarm events").arg(r.alarm_events.size())),
      r.closed_cleanly ? "end: " + or_na(r.end_reason)
                       : QStringLiteral("the report covers the frames it holds")};
  for (std::size_t i = 0; i < figures.size(); ++i) {
    const double fx = qx + qw * static_cast<double>(i);
    sheet.text(QRectF(fx, y + 19, qw - 6, 11), figures[i].first, kSmallPt,
               Qt::AlignLeft | Qt::AlignVCenter, false, kMuted);
    const bool bad = (i == 1 && r.dropped_frames > 0) || (i == 2 && r.coil_alarms > 0) ||
                     (i == 3 && !r.closed_cleanly);
    sheet.fitted(QRectF(fx, y + 30, qw - 6, 13), figures[i].second, 10.0, 6.0,
                 Qt::AlignLeft | Qt::AlignVCenter, true, bad ? kWarn : kInk);
    sheet.fitted(QRectF(fx, y + 42, qw - 6, 10), details[i], 6.5, 5.5,
                 Qt::AlignLeft | Qt::AlignVCenter, false, kMuted);
  }
  // Valid share per pair: the name above, the share below; the knee pairs bold.
  const std::size_t n = std::max<std::size_t>(1, r.quality.size());
  const double pw = std::min(80.0, (qbox.width() - 16) / static_cast<double>(n));
  sheet.rule(y + 56, qx, qbox.right() - 8, QColor(222, 225, 230), 0.5);
  for (std::size_t i = 0; i < r.quality.size(); ++i) {
    const io::PairQuality& q = r.quality[i];
    const bool knee = q.pair == r.left_knee_pair || q.pair == r.right_knee_pair;
    const double px = qx + pw * static_cast<double>(i);
    sheet.fitted(QRectF(px, y + 58, pw - 4, 10), qs(q.pair) + (knee ? " (knee)" : ""), kSmallPt,
                 5.5, Qt::AlignLeft | Qt::AlignVCenter, false, kMuted);
    sheet.fitted(QRectF(px, y + 68, pw - 4, 12), fixed(q.valid_percent, 1) + " %", kBodyPt, 6.0,
                 Qt::AlignLeft | Qt::AlignVCenter, knee);
  }
  y = qbox.bottom() + 12;

  // Gait parameters: the CSV's strings, verbatim.
  sheet.section(y, "Gait parameters, left vs right");
  sheet.text(QRectF(kMarginPt, y, kContentWidthPt, 15),
             "as metrack gait prints them; unrounded in the gait CSV (metrack export --gait-csv)",
             kSmallPt, Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  y += 19;
  // Columns: parameter, unit, left, right, SI, each as wide as its widest
  // entry, and one font size for the whole table: the largest (up to the
  // body size) at which every entry fits. The numbers are the CSV's rounded
  // as `metrack gait` rounds them (gait_display_table): a clinician reads
  // 1.056 s, and the CSV keeps every digit for those who compute with it.
  //
  // An uncalibrated session: the rows its rig biases (distances, knee-pair
  // ranges and their SI; ClinicianReport::gait_row_not_comparable) carry a
  // dagger after their name and grey values, and the line above the table
  // says why, on this page beside the numbers rather than only in the notes.
  const auto not_comparable = [&r](std::size_t i) {
    return i < r.gait_row_not_comparable.size() && r.gait_row_not_comparable[i];
  };
  // The band column (ClinicianReport::gait_row_band): a value outside its
  // band carries an arrow (above / below) and is drawn in the warning colour.
  const auto mark_of = [&r](std::size_t i, std::size_t c) {
    const auto& marks = c == 2 ? r.gait_row_left_mark : r.gait_row_right_mark;
    return (c == 2 || c == 3) && i < marks.size() ? marks[i] : gait::BandMark::kNoValue;
  };
  const auto cell_text = [&](std::size_t i, std::size_t c) {
    if (c == 5) return i < r.gait_row_band.size() ? qs(r.gait_row_band[i]) : QString();
    const QString t = qs(r.gait_display_rows[i][c]);
    if (mark_of(i, c) == gait::BandMark::kAbove) return QStringLiteral("\u25b2 ") + t;
    if (mark_of(i, c) == gait::BandMark::kBelow) return QStringLiteral("\u25bc ") + t;
    return c == 0 && not_comparable(i) ? t + QStringLiteral(" \u2020") : t;
  };
  if (r.uncalibrated_distances) {
    y = sheet.paragraph(kMarginPt, y, kContentWidthPt,
                        "\u2020 uncalibrated: not comparable. This session has no calibration: "
                        "each pair's own bias enters its distances and ranges, so these values "
                        "and their left-right SI reflect the two pairs' errors as much as the "
                        "gait. Timing (stride and step times, cadence) is not affected.",
                        kSmallPt, kWarn) +
        4;
  }
  constexpr std::size_t kCols = 6;
  const std::array<QString, kCols> heads = {"parameter", "unit", "left", "right", "SI (%)",
                                            "band"};
  std::array<double, kCols> natural{};  // at kBodyPt
  for (std::size_t c = 0; c < kCols; ++c) natural[c] = sheet.width(heads[c], kBodyPt, true);
  for (std::size_t i = 0; i < r.gait_display_rows.size(); ++i)
    for (std::size_t c = 0; c < kCols; ++c)
      natural[c] = std::max(natural[c], sheet.width(cell_text(i, c), kBodyPt));
  constexpr double kCellPadPt = 9.0;
  double natural_sum = 0;
  for (const double w : natural) natural_sum += w;
  const double room = kContentWidthPt - kCols * kCellPadPt;
  const double table_pt =
      std::clamp(std::floor(kBodyPt * std::min(1.0, room / natural_sum) * kFontGrid) / kFontGrid,
                 6.0, kBodyPt);
  std::array<double, kCols> cw{};
  const double scale = table_pt / kBodyPt;
  const double spare = std::max(0.0, room - natural_sum * scale);
  for (std::size_t c = 0; c < kCols; ++c)
    cw[c] = natural[c] * scale + kCellPadPt + (c >= 2 ? spare / 4.0 : 0.0);  // spare to numbers
  const double table_bottom = kCurvePlotOuter.top() - 52;
  const double row_h = std::clamp(
      (table_bottom - y) / static_cast<double>(r.gait_display_rows.size() + 1), 9.0, 13.0);
  sheet.box(QRectF(kMarginPt, y, kContentWidthPt, row_h), kHeadFill, QColor());
  double cx = kMarginPt;
  for (std::size_t c = 0; c < kCols; ++c) {
    const int align = (c >= 2 ? Qt::AlignRight : Qt::AlignLeft) | Qt::AlignVCenter;
    sheet.fitted(QRectF(cx + kCellPadPt / 2, y, cw[c] - kCellPadPt, row_h), heads[c], table_pt, 6.0,
                 align, true);
    cx += cw[c];
  }
  y += row_h;
  for (std::size_t i = 0; i < r.gait_display_rows.size(); ++i) {
    const auto& row = r.gait_display_rows[i];
    if (i % 2 == 1) sheet.box(QRectF(kMarginPt, y, kContentWidthPt, row_h), kStripe, QColor());
    cx = kMarginPt;
    for (std::size_t c = 0; c < kCols && (c < row.size() || c == 5); ++c) {
      const QRectF cell(cx + kCellPadPt / 2, y, cw[c] - kCellPadPt, row_h);
      const bool outside = mark_of(i, c) == gait::BandMark::kAbove ||
                           mark_of(i, c) == gait::BandMark::kBelow;
      sheet.fitted(cell, cell_text(i, c), table_pt, 6.0,
                   (c >= 2 ? Qt::AlignRight : Qt::AlignLeft) | Qt::AlignVCenter, outside,
                   outside ? kWarn
                           : (c == 1 || c == 5 || (c >= 2 && not_comparable(i)) ? kMuted : kInk));
      cx += cw[c];
    }
    y += row_h;
  }
  sheet.rule(y);
  sheet.text(QRectF(kMarginPt, y + 2, kContentWidthPt, 11),
             "SI = (R \u2212 L) / (0.5 (R + L)) \u00d7 100, positive: the right value is larger. "
             "Distances in cm. Definitions on page 2.",
             kSmallPt, Qt::AlignLeft | Qt::AlignVCenter, false, kMuted);

  sheet.fitted(QRectF(kMarginPt, y + 13, kContentWidthPt, 11),
               QString("Band \u201c%1\u201d: the published mean \u00b1 1 SD (sources on page 2); "
                       "\u25b2 above, \u25bc below it.")
                   .arg(or_na(r.band_name)),
               kSmallPt, 5.5, Qt::AlignLeft | Qt::AlignVCenter, false, kMuted);

  // Stride curves: knee flexion with a static trial, else the distances.
  const bool angles = !r.knee_flexion.empty();
  const double cy = kCurvePlotOuter.top() - 20;
  sheet.section(cy, angles ? "Knee flexion over the stride" : "Knee-pair distance over the stride");
  sheet.text(QRectF(kMarginPt, cy, kContentWidthPt, 15),
             "mean \u00b1 SD over each leg's strides; left red, right blue", kSmallPt,
             Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  draw_curve_plot(p, r);
  const QString events =
      "time-normalized: 0 % and 100 % are its stride events (the minimum of the knee-pair "
      "distance, swing-phase knee flexion; not heel strike). Shaded: \u00b1 1 SD.";
  sheet.paragraph(
      kMarginPt, kCurvePlotOuter.bottom() + 2, kContentWidthPt,
      angles ? QString("Knee flexion of each leg (from its knee pair, left %1, right %2) over "
                       "that leg's own strides, in degrees, flexion positive, 0 = the static "
                       "trial's posture (joint coordinate system, Grood & Suntay 1983; static "
                       "trial %3); ")
                       .arg(qs(r.left_knee_pair), qs(r.right_knee_pair), qs(r.static_trial)) +
                   events
             : QString("Each leg's knee pair (left %1, right %2) over that leg's own strides, ")
                       .arg(qs(r.left_knee_pair), qs(r.right_knee_pair)) +
                   events,
      kSmallPt, kMuted);
  draw_footer(sheet, r, 0, pages);
}

// ---- page 2 -----------------------------------------------------------------

void draw_page_2(QPainter& p, const ClinicianReport& r, int pages) {
  const Sheet sheet(p);
  // Running header: whose report this page belongs to.
  sheet.fitted(QRectF(kMarginPt, 36, kContentWidthPt - 140, 14),
               QString("%1 \u00b7 %2 \u00b7 %3")
                   .arg(or_na(r.subject), readable_utc(r.start_time_utc), or_na(r.task)),
               kBodyPt, 6.5, Qt::AlignLeft | Qt::AlignVCenter, true);
  sheet.text(QRectF(kMarginPt, 36, kContentWidthPt, 14), "Gait analysis report", kBodyPt,
             Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  sheet.rule(54, kMarginPt, kA4WidthPt - kMarginPt, QColor(60, 72, 96), 1.2);

  // The trace.
  double y = 66;
  sheet.section(y,
                QString("Knee-pair distances, %1 s").arg(fixed(r.trace_to_s - r.trace_from_s, 1)));
  sheet.text(QRectF(kMarginPt, y, kContentWidthPt, 15),
             QString("from the middle of the range: %1 to %2 s")
                 .arg(fixed(r.trace_from_s, 2), fixed(r.trace_to_s, 2)),
             kSmallPt, Qt::AlignRight | Qt::AlignVCenter, false, kMuted);
  draw_trace_plot(p, r);
  y = sheet.paragraph(kMarginPt, kTracePlotOuter.bottom() + 2, kContentWidthPt,
                      "Dashed lines: stride events (left red, right blue). A gap in a line: "
                      "no valid estimate there (n/a).",
                      kSmallPt, kMuted) +
      14;

  // The notes are measured first: the events table gets what they leave.
  QStringList notes;
  notes << QString(
               "Knee pairs (knee-flexion proxies, thigh to shank of one leg): left %1 = %2; "
               "right %3 = %4.")
               .arg(qs(r.left_knee_pair), or_na(r.left_knee_nodes), qs(r.right_knee_pair),
                    or_na(r.right_knee_nodes));
  notes << "Stride: from one stride event of a leg to its next; an event is the minimum of that "
           "leg's knee-pair distance (swing-phase knee flexion), not heel strike. Strides cut by "
           "the range's start or end, or broken by an n/a gap, are left out and counted in the "
           "table.";
  notes << "Step time: right = from a left event to the next right event, left = right to left. "
           "Cadence, both legs = 120 / mean stride time (two steps per stride).";
  notes << "Data quality: valid = the estimate of a pair in a frame is valid. Dropped frames = "
           "frames without samples (every pair \u201cNaN or Inf input\u201d: how the recorder "
           "writes a frame lost to an overrun). Coil alarms = stretches of frames in which a "
           "pair reports a silent coil.";
  if (r.uncalibrated_distances)
    notes << "The distances are uncalibrated: each pair's own bias enters the distances and "
             "ranges, so a left-right SI of a distance reflects the two pairs' errors as much as "
             "the gait.";
  notes << "Calibration rule: in a session recorded without a calibration, every parameter in "
           "metres (absolute distances, knee-pair ranges) and its SI is marked \u2020 "
           "\u201cuncalibrated: not comparable\u201d on page 1; its value is still the one "
           "`metrack gait` computes. Timing parameters (stride and step times, cadence and "
           "their SI) and counts are never marked.";
  if (!r.band_name.empty()) {
    QStringList sources;
    for (const auto& c : r.band_citations) sources << qs(c);
    notes << QString("Normative band \u201c%1\u201d (page 1, beside the parameters): %2; the "
                     "band is the published mean \u00b1 1 SD, a value outside it is marked "
                     "\u25b2 above or \u25bc below. Sources: %3.")
                 .arg(qs(r.band_name), qs(r.band_title), sources.join("; "));
  }
  if (!r.stride_edits_note.empty())
    notes << qs(r.stride_edits_note.substr(0, 1)).toUpper() + qs(r.stride_edits_note.substr(1)) +
                 ": the gait parameters and curves use the edited events.";
  QStringList warnings;
  for (const auto& w : r.warnings) warnings << qs(w);
  const double note_w = kContentWidthPt;
  double notes_h = 22;
  for (const auto& n : notes) notes_h += sheet.wrapped_height(n, note_w - 10, kSmallPt) + 3;
  for (const auto& w : warnings) notes_h += sheet.wrapped_height(w, note_w - 10, kSmallPt) + 3;
  const double notes_top = kFooterRulePt - 8 - notes_h;

  // Events.
  sheet.section(y, "Events");
  y += 19;
  sheet.text(QRectF(kMarginPt, y, kContentWidthPt, 12),
             QString("Stride events: %1 left, %2 right%3 (every one is in the BIDS events export).")
                 .arg(r.stride_events_left)
                 .arg(r.stride_events_right)
                 .arg(r.stride_events_edited > 0
                          ? QString(", %1 edited by hand").arg(r.stride_events_edited)
                          : QString()),
             kBodyPt);
  y += 15;
  if (r.events.empty()) {
    sheet.text(QRectF(kMarginPt, y, kContentWidthPt, 12),
               "No events were marked in the session within the range.", kBodyPt,
               Qt::AlignLeft | Qt::AlignVCenter, false, kMuted);
    y += 14;
  } else {
    constexpr double kEventRowPt = 11.5;
    sheet.box(QRectF(kMarginPt, y, kContentWidthPt, kEventRowPt), kHeadFill, QColor());
    sheet.text(QRectF(kMarginPt + 4, y, 70, kEventRowPt), "time (s)", kBodyPt,
               Qt::AlignRight | Qt::AlignVCenter, true);
    sheet.text(QRectF(kMarginPt + 90, y, kContentWidthPt - 94, kEventRowPt), "event", kBodyPt,
               Qt::AlignLeft | Qt::AlignVCenter, true);
    y += kEventRowPt;
    const std::size_t room =
        static_cast<std::size_t>(std::max(1.0, std::floor((notes_top - 16 - y) / kEventRowPt)));
    const std::size_t shown = r.events.size() <= room ? r.events.size() : (room > 1 ? room - 1 : 1);
    for (std::size_t i = 0; i < shown; ++i) {
      const io::ReportEvent& e = r.events[i];
      if (i % 2 == 1)
        sheet.box(QRectF(kMarginPt, y, kContentWidthPt, kEventRowPt), kStripe, QColor());
      sheet.text(QRectF(kMarginPt + 4, y, 70, kEventRowPt), fixed(e.time_s, 2), kBodyPt,
                 Qt::AlignRight | Qt::AlignVCenter);
      sheet.fitted(QRectF(kMarginPt + 90, y, kContentWidthPt - 94, kEventRowPt), qs(e.label),
                   kBodyPt, 6.5, Qt::AlignLeft | Qt::AlignVCenter);
      y += kEventRowPt;
    }
    if (shown < r.events.size()) {
      sheet.text(QRectF(kMarginPt + 90, y, kContentWidthPt - 94, kEventRowPt),
                 QString("\u2026 and %1 more (metrack export --bids lists every event)")
                     .arg(r.events.size() - shown),
                 kBodyPt, Qt::AlignLeft | Qt::AlignVCenter, false, kMuted);
      y += kEventRowPt;
    }
    sheet.rule(y);
  }

  // Notes and warnings, right below (the events table left them room).
  y += 14;
  sheet.section(y, "Notes");
  y += 20;
  for (const auto& w : warnings) {
    sheet.text(QRectF(kMarginPt, y, 10, 10), "!", kSmallPt, Qt::AlignLeft | Qt::AlignTop, true,
               kWarn);
    y = sheet.paragraph(kMarginPt + 10, y, note_w - 10, "Warning: " + w, kSmallPt, kWarn) + 3;
  }
  for (const auto& n : notes) {
    sheet.text(QRectF(kMarginPt, y, 10, 10), "\u2022", kSmallPt, Qt::AlignLeft | Qt::AlignTop);
    y = sheet.paragraph(kMarginPt + 10, y, note_w - 10, n, kSmallPt) + 3;
  }
  draw_footer(sheet, r, 1, pages);
}

}  // namespace

int report_page_count(const io::ClinicianReport&) {
  return 2;
}

void paint_report_page(QPainter& painter, const QRectF& page_rect,
                       const io::ClinicianReport& report, int page) {
  const int pages = report_page_count(report);
  if (page < 0 || page >= pages) return;
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing, true);
  painter.setRenderHint(QPainter::TextAntialiasing, true);
  painter.translate(page_rect.topLeft());
  painter.scale(page_rect.width() / kA4WidthPt, page_rect.height() / kA4HeightPt);
  if (page == 0)
    draw_page_1(painter, report, pages);
  else
    draw_page_2(painter, report, pages);
  painter.restore();
}

QRectF report_curve_plot_rect(const QRectF& page_rect) {
  const QRectF data = kCurvePlotOuter.adjusted(kPlotMargins.left(), kPlotMargins.top(),
                                               -kPlotMargins.right(), -kPlotMargins.bottom());
  const double kx = page_rect.width() / kA4WidthPt, ky = page_rect.height() / kA4HeightPt;
  return {page_rect.x() + data.x() * kx, page_rect.y() + data.y() * ky, data.width() * kx,
          data.height() * ky};
}

QImage render_report_page(const io::ClinicianReport& report, int page, int width_px) {
  const int w = std::max(1, width_px);
  const int h = static_cast<int>(std::lround(w * kA4HeightPt / kA4WidthPt));
  QImage image(w, h, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter painter(&image);
  paint_report_page(painter, QRectF(0, 0, w, h), report, page);
  painter.end();
  return image;
}

}  // namespace metrack::ui
