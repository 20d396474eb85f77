// The Review workspace's range (review_workspace.h): the overview strip and
// its markers, the distance grid of the range, and the statistics table, whose
// figures core computes (core/review/range_statistics.h).
#include "ui/review/review_workspace.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QTableWidget>
#include <QVBoxLayout>

#include "core/review/range_statistics.h"
#include "io/export/csv_export.h"
#include "io/review/session_overview.h"
#include "ui/plots/plot_widget.h"
#include "ui/review/review_colors.h"
#include "ui/widgets/tile_grid.h"

namespace metrack::ui {

namespace {

constexpr int kOverviewColumns = 1000;
constexpr std::size_t kMaxPointsPerCurve = 4000;

// Min and max per bucket, in the order they occur, so that a long range keeps
// its extremes in at most kMaxPointsPerCurve points (drawing only: no DSP).
void decimate(const std::vector<double>& t, const std::vector<double>& y, std::size_t first,
              std::size_t last, std::vector<double>& xo, std::vector<double>& yo) {
  xo.clear();
  yo.clear();
  const std::size_t n = last - first;
  if (n <= kMaxPointsPerCurve) {
    xo.assign(t.begin() + static_cast<std::ptrdiff_t>(first),
              t.begin() + static_cast<std::ptrdiff_t>(last));
    yo.assign(y.begin() + static_cast<std::ptrdiff_t>(first),
              y.begin() + static_cast<std::ptrdiff_t>(last));
    return;
  }
  const std::size_t buckets = kMaxPointsPerCurve / 2;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = first + n * b / buckets, hi = first + n * (b + 1) / buckets;
    std::size_t imin = lo, imax = lo;
    bool any = false;
    for (std::size_t i = lo; i < hi; ++i) {
      if (!std::isfinite(y[i])) continue;
      if (!any || y[i] < y[imin]) imin = i;
      if (!any || y[i] > y[imax]) imax = i;
      any = true;
    }
    if (!any) {
      xo.push_back(t[lo]);
      yo.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const std::size_t a = std::min(imin, imax), c = std::max(imin, imax);
    xo.push_back(t[a]);
    yo.push_back(y[a]);
    if (c != a) {
      xo.push_back(t[c]);
      yo.push_back(y[c]);
    }
  }
}

std::vector<double>& in_cm(std::vector<double>& v) {
  for (double& x : v) x *= review_colors::kCmPerM;
  return v;
}

QString cm(double m) {
  return std::isfinite(m) ? QString::number(m * 100.0, 'f', 2) : "n/a";
}

}  // namespace

void ReviewWorkspace::rebuildGrid() {
  grid_->clearTiles();  // each pair's title and plot
  pair_plots_.clear();
  pair_titles_.clear();
  const auto& names = overview_->reader().layout().pair_names;
  for (std::size_t p = 0; p < names.size(); ++p) {
    auto* tile = new QWidget(grid_->content());
    auto* tile_layout = new QVBoxLayout(tile);
    tile_layout->setContentsMargins(0, 0, 0, 0);
    auto* title = new QLabel(QString::fromStdString(names[p]));
    title->setAlignment(Qt::AlignCenter);
    QFont f = title->font();
    f.setBold(true);
    title->setFont(f);
    auto* plot = new PlotWidget;
    plot->setObjectName("pairPlot" + QString::fromStdString(names[p]));
    plot->addStaticCurve(review_colors::kReference, "reference", true);  // referenceCurve()
    plot->addStaticCurve(review_colors::kDistance, "estimate");          // distanceCurve()
    plot->setYAuto(true, 0.02 * review_colors::kCmPerM);
    plot->setYTickCount(4);
    plot->setYLabel("cm");
    tile_layout->addWidget(title);
    tile_layout->addWidget(plot, 1);
    grid_->addTile(tile);
    pair_plots_.push_back(plot);
    pair_titles_.push_back(title);
  }
}

void ReviewWorkspace::setOverviewPair(int pair) {
  if (pair >= 0 && pair < pair_combo_->count()) pair_combo_->setCurrentIndex(pair);
  refreshOverview();
}

void ReviewWorkspace::refreshOverview() {
  if (!overview_) return;
  const int pair = std::max(0, pair_combo_->currentIndex());
  const std::int64_t n = overview_->frame_count();
  const double t0 = overview_->first_time_s(), period = overview_->frame_period_s();
  std::vector<double> x, lo, hi;
  const auto e =
      overview_->distance_envelope(static_cast<std::size_t>(pair), 0, n, kOverviewColumns);
  if (!e.min.empty()) {
    const std::size_t cols = e.min.size();
    for (std::size_t c = 0; c < cols; ++c)
      x.push_back(t0 + (static_cast<double>(c) + 0.5) * static_cast<double>(n) /
                           static_cast<double>(cols) * period);
    lo = e.min;
    hi = e.max;
  } else {
    // Fewer than a pyramid block per column: the frames themselves, at
    // most kOverviewColumns columns of their min and max (drawing only).
    const auto w = overview_->reader().read_frames(0, n);
    const auto& d = w.distance_m.at(static_cast<std::size_t>(pair));
    const std::size_t frames = w.time_s.size();
    const std::size_t cols = std::min<std::size_t>(frames, kOverviewColumns);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t c = 0; c < cols; ++c) {
      const std::size_t a = frames * c / cols, b = frames * (c + 1) / cols;
      double mn = nan, mx = nan;
      for (std::size_t i = a; i < b; ++i) {
        if (!std::isfinite(d[i])) continue;
        mn = std::isnan(mn) ? d[i] : std::min(mn, d[i]);
        mx = std::isnan(mx) ? d[i] : std::max(mx, d[i]);
      }
      x.push_back(0.5 * (w.time_s[a] + w.time_s[b - 1]));
      lo.push_back(mn);
      hi.push_back(mx);
    }
  }
  overview_columns_ = static_cast<int>(x.size());
  overview_plot_->setCurveData(overview_min_, x, in_cm(lo));
  overview_plot_->setCurveData(overview_max_, x, in_cm(hi));
  overview_plot_->setXRange(t0, t0 + std::max(overview_->duration_s(), 1e-3));
  refreshMarkers();
}

void ReviewWorkspace::refreshMarkers() {
  overview_plot_->clearMarkers();
  overview_plot_->addVerticalMarker(from_s_, QColor(0x2c, 0xa0, 0x2c), "from", Qt::SolidLine);
  overview_plot_->addVerticalMarker(to_s_, QColor(0x2c, 0xa0, 0x2c), "to", Qt::SolidLine);
  overview_plot_->refresh();
}

void ReviewWorkspace::setRange(double from_s, double to_s) {
  if (!overview_) {
    from_s_ = from_s;
    to_s_ = to_s;
    return;
  }
  const double lo = std::min(0.0, overview_->first_time_s());
  const double hi = overview_->first_time_s() + overview_->duration_s();
  if (!std::isfinite(from_s)) from_s = lo;
  if (!std::isfinite(to_s)) to_s = hi;
  if (to_s < from_s) std::swap(from_s, to_s);
  from_s = std::clamp(from_s, lo, hi);
  to_s = std::clamp(to_s, lo, hi);
  from_s_ = from_s;
  to_s_ = to_s;
  updating_ = true;
  from_box_->setValue(from_s_);
  to_box_->setValue(to_s_);
  updating_ = false;
  refreshRange();
  refreshMarkers();
  showGaitText();  // marks results of another range as such
}

void ReviewWorkspace::refreshRange() {
  const auto& layout = overview_->reader().layout();
  const std::size_t pairs = layout.pair_names.size();
  // One frame of margin either side, then the frames of the range by time
  // (review::frames_in_range).
  const std::int64_t first = std::max<std::int64_t>(0, overview_->frame_at(from_s_) - 1);
  const std::int64_t last = std::min(overview_->frame_count(), overview_->frame_at(to_s_) + 2);
  const io::SessionWindow w =
      overview_->reader().read_frames(first, std::max<std::int64_t>(0, last - first));
  const auto& t = w.time_s;
  const review::FrameSpan range = review::frames_in_range(t, from_s_, to_s_);
  const std::size_t a = range.first, b = range.last, n = range.size();
  range_frames_ = static_cast<std::int64_t>(n);

  range_stats_.assign(pairs, {});
  const bool reference = overview_->has_reference();
  std::vector<double> x, y;
  for (std::size_t p = 0; p < pairs; ++p) {
    const auto& d = w.distance_m[p];
    const bool has_ref =
        reference && p < w.reference_distance_m.size() && !w.reference_distance_m[p].empty();
    const std::span<const double> ref =
        has_ref ? std::span<const double>(w.reference_distance_m[p]).subspan(a, n)
                : std::span<const double>();
    range_stats_[p] =
        review::pair_range_statistics(std::span<const double>(d).subspan(a, n),
                                      std::span<const std::uint8_t>(w.reason[p]).subspan(a, n), ref);
    // The grid.
    if (p < pair_plots_.size()) {
      PlotWidget* plot = pair_plots_[p];
      decimate(t, d, a, b, x, y);
      plot->setCurveData(distanceCurve(), x, in_cm(y));
      if (has_ref) {
        decimate(t, w.reference_distance_m[p], a, b, x, y);
      } else {
        x.clear();
        y.clear();
      }
      plot->setCurveData(referenceCurve(), x, in_cm(y));
      // The legend on the first plot only: the grid's plots are small, and
      // every one has the same two curves.
      plot->setLegendVisible(p == 0 && has_ref);
      plot->setXRange(from_s_, to_s_ > from_s_ ? to_s_ : from_s_ + 1e-3);
      plot->refresh();
    }
  }

  // The table.
  // The error against the reference right after the pair's validity: at the
  // default window size the n/a-by-reason columns would push it off-screen.
  QStringList header = {"Pair", "Frames", "Valid %"};
  if (reference)
    header << "Samples"
           << "MAE cm"
           << "Bias cm"
           << "RMSE cm"
           << "Max |error| cm";
  for (std::uint8_t c = 1; c < review::kRangeReasonCodes; ++c)
    header << QString("n/a: %1").arg(QString::fromStdString(io::reason_text(c)));
  header << "n/a: other";
  stats_table_->clear();
  stats_table_->setColumnCount(static_cast<int>(header.size()));
  stats_table_->setHorizontalHeaderLabels(header);
  stats_table_->setRowCount(static_cast<int>(pairs));
  for (std::size_t p = 0; p < pairs; ++p) {
    int col = 0;
    auto put = [&](const QString& text) {
      auto* item = new QTableWidgetItem(text);
      if (col > 0) item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
      stats_table_->setItem(static_cast<int>(p), col++, item);
    };
    put(QString::fromStdString(layout.pair_names[p]));
    put(QString::number(n));
    const review::PairRangeStatistics& r = range_stats_[p];
    put(n ? QString::number(100.0 * static_cast<double>(r.valid_frames) / static_cast<double>(n),
                            'f', 1)
          : "n/a");
    if (reference) {
      const auto& s = r.error;
      put(QString::number(s.count));
      put(cm(s.mae_m));
      put(cm(s.mean_error_m));
      put(cm(s.rmse_m));
      put(cm(r.max_abs_error_m));
    }
    for (std::uint8_t c = 1; c <= review::kRangeReasonCodes; ++c)
      put(QString::number(r.frames_by_reason[c]));
  }
  stats_table_->resizeColumnsToContents();
  status_->setText(
      QString("Range %1 – %2 s: %3 frames").arg(from_s_, 0, 'f', 2).arg(to_s_, 0, 'f', 2).arg(n));
}

std::vector<calibration::PairErrorStats> ReviewWorkspace::rangeStatistics() const {
  std::vector<calibration::PairErrorStats> out;
  for (const auto& s : range_stats_) out.push_back(s.error);
  return out;
}

std::vector<double> ReviewWorkspace::rangeMaxAbsError() const {
  std::vector<double> out;
  for (const auto& s : range_stats_) out.push_back(s.max_abs_error_m);
  return out;
}

std::vector<std::int64_t> ReviewWorkspace::rangeValidFrames() const {
  std::vector<std::int64_t> out;
  for (const auto& s : range_stats_) out.push_back(s.valid_frames);
  return out;
}

}  // namespace metrack::ui
