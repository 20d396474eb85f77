// The calibration wizard's page 5, results (calibrate_workspace.h).
#include "ui/calibrate/calibrate_workspace.h"

#include <algorithm>
#include <cmath>

#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>

#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "io/calibration_json.h"
#include "io/distances_tsv.h"
#include "io/output_file.h"
#include "io/rig_json.h"
#include "ui/calibrate/gated_page.h"
#include "ui/calibrate/wizard_widgets.h"
#include "ui/plots/plot_widget.h"

namespace metrack::ui {

namespace {

using wizard::cm;
using wizard::message_label;
using wizard::show_message;

// A pair's MAE pooled over recordings (the MAE is a mean: weighted by count).
struct Pooled {
  std::size_t count = 0;
  double before_sum = 0.0, after_sum = 0.0;
  double before() const { return count ? before_sum / static_cast<double>(count) : std::nan(""); }
  double after() const { return count ? after_sum / static_cast<double>(count) : std::nan(""); }
};

std::map<std::string, Pooled> pooled(const std::vector<io::PairEvaluation>& evals) {
  std::map<std::string, Pooled> out;
  for (const auto& e : evals) {
    if (e.before.count == 0) continue;
    Pooled& p = out[e.pair];
    p.count += e.before.count;
    p.before_sum += e.before.mae_m * static_cast<double>(e.before.count);
    p.after_sum += e.after.mae_m * static_cast<double>(e.after.count);
  }
  return out;
}


}  // namespace

// ---- page 5: results ----------------------------------------------------

QWizardPage* CalibrateWorkspace::buildResultsPage() {
  auto* page = new GatedPage(this);
  page->setTitle("5  Results");
  page->setSubTitle(
      "Mean absolute error before and after calibration (paper Table 1), per pair pooled over "
      "the recordings; mean and max as `metrack calibrate` prints them (over every pair of every "
      "recording).");
  auto* layout = new QVBoxLayout(page);
  auto* split = new QSplitter(Qt::Vertical, page);
  results_table_ =
      wizard::make_table({"pair", "training samples", "training before (cm)", "training after (cm)",
                          "validation before (cm)", "validation after (cm)"},
                         split);
  results_table_->setObjectName("calibrationResults");
  results_table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  auto* scatter_box = new QWidget(split);
  auto* scatter_layout = new QVBoxLayout(scatter_box);
  scatter_layout->setContentsMargins(0, 0, 0, 0);
  auto* pick = new QHBoxLayout;
  scatter_pair_ = new QComboBox(scatter_box);
  pick->addWidget(new QLabel("error against the reference distance, pair", scatter_box));
  pick->addWidget(scatter_pair_);
  pick->addStretch(1);
  scatter_ = new PlotWidget(scatter_box);
  scatter_->setXLabel("reference distance (cm)");
  scatter_->setYLabel("error (cm)");
  scatter_->setYAuto(true, 0.5);
  scatter_before_ = scatter_->addStaticCurve(QColor(150, 150, 150), "before");
  scatter_after_ = scatter_->addStaticCurve(QColor(31, 119, 180), "after");
  scatter_->setCurveStyle(scatter_before_, PlotWidget::CurveStyle::kDots);
  scatter_->setCurveStyle(scatter_after_, PlotWidget::CurveStyle::kDots);
  scatter_->setLegendVisible(true);
  scatter_->addHorizontalMarker(0.0, QColor(0, 0, 0));
  scatter_->setMinimumHeight(200);
  scatter_layout->addLayout(pick);
  scatter_layout->addWidget(scatter_, 1);
  split->addWidget(results_table_);
  split->addWidget(scatter_box);
  results_message_ = message_label(page);
  layout->addWidget(split, 1);
  layout->addWidget(results_message_);
  connect(scatter_pair_, &QComboBox::currentIndexChanged, this, [this] { refreshScatter(); });
  page->setOnEnter([this] { refreshResults(); });
  page->setComplete([this] { return report_.has_value(); });
  return page;
}

void CalibrateWorkspace::refreshResults() {
  if (!results_table_ || !rig_) return;
  results_table_->setRowCount(0);
  if (!report_) return;
  const auto train = pooled(report_->training);
  const auto valid = pooled(report_->validation);
  const auto names = io::pair_names(*rig_);
  QStringList warnings;
  int row = 0;
  for (const auto& name : names) {
    results_table_->insertRow(row);
    const auto t = train.find(name);
    const auto v = valid.find(name);
    const Pooled none;
    const Pooled& tp = t == train.end() ? none : t->second;
    const Pooled& vp = v == valid.end() ? none : v->second;
    results_table_->setItem(row, 0, wizard::cell(QString::fromStdString(name)));
    results_table_->setItem(row, 1, wizard::cell(QString::number(tp.count), true));
    results_table_->setItem(row, 2, wizard::cell(cm(tp.before()), true));
    results_table_->setItem(row, 3, wizard::cell(cm(tp.after()), true));
    results_table_->setItem(row, 4, wizard::cell(cm(vp.before()), true));
    results_table_->setItem(row, 5, wizard::cell(cm(vp.after()), true));
    // Overfitting or extrapolation: validation much worse than training.
    if (vp.count && tp.count && vp.after() > 2.0 * tp.after() && vp.after() - tp.after() > 0.001) {
      results_table_->item(row, 5)->setForeground(QColor(176, 0, 32));
      warnings << QString(
                      "%1: validation %2 cm against training %3 cm — the calibration does not "
                      "generalize (validation motion outside the training range?)")
                      .arg(QString::fromStdString(name), cm(vp.after()), cm(tp.after()));
    }
    if (vp.count && vp.after() > vp.before())
      warnings << QString("%1: calibrated is worse than uncalibrated on validation")
                      .arg(QString::fromStdString(name));
    ++row;
  }
  const auto summary_row = [&](const QString& label, bool max) {
    results_table_->insertRow(row);
    const io::MaeSummary tb = io::summarize(report_->training, false),
                         ta = io::summarize(report_->training, true),
                         vb = io::summarize(report_->validation, false),
                         va = io::summarize(report_->validation, true);
    auto f = [max](const io::MaeSummary& s) { return s.pairs ? (max ? s.max_m : s.mean_m) : NAN; };
    results_table_->setItem(row, 0, wizard::cell(label));
    results_table_->setItem(row, 1, wizard::cell("", true));
    results_table_->setItem(row, 2, wizard::cell(cm(f(tb)), true));
    results_table_->setItem(row, 3, wizard::cell(cm(f(ta)), true));
    results_table_->setItem(row, 4, wizard::cell(cm(f(vb)), true));
    results_table_->setItem(row, 5, wizard::cell(cm(f(va)), true));
    for (int c = 0; c < 6; ++c) {
      QFont font = results_table_->item(row, c)->font();
      font.setBold(true);
      results_table_->item(row, c)->setFont(font);
    }
    ++row;
  };
  summary_row("mean MAE", false);
  summary_row("max MAE", true);
  for (const auto& w : report_->warnings) warnings << QString::fromStdString(w);
  if (report_->validation.empty())
    warnings << "No validation recording: the training error alone overstates the accuracy";
  show_message(results_message_, warnings.isEmpty() ? "No warnings." : warnings.join("\n"),
               !warnings.isEmpty());
  if (scatter_pair_->count() != static_cast<int>(names.size())) {
    scatter_pair_->clear();
    for (const auto& n : names) scatter_pair_->addItem(QString::fromStdString(n));
  }
  refreshScatter();
}

void CalibrateWorkspace::refreshScatter() {
  if (!scatter_ || !report_) return;
  const std::string pair = scatter_pair_->currentText().toStdString();
  auto recs = trained(true);
  const bool validation = !recs.empty();
  if (!validation) recs = trained(false);
  std::vector<double> x, before, after, x2;
  for (const io::RecordingFields* r : recs) {
    const io::PairSeries* p = r->find(pair);
    if (!p) continue;
    const auto b = io::pair_distances(*p, nullptr);
    const auto a = io::pair_distances(*p, &report_->calibration);
    const std::size_t step = std::max<std::size_t>(1, p->time_s.size() / 3000);
    for (std::size_t n = 0; n < p->time_s.size(); n += step) {
      const double truth = p->truth_m[n];
      if (!std::isfinite(truth) || truth > report_->calibration.max_distance_m) continue;
      if (std::isfinite(b[n])) {
        x.push_back(100.0 * truth);
        before.push_back(100.0 * (b[n] - truth));
      }
      if (std::isfinite(a[n])) {
        x2.push_back(100.0 * truth);
        after.push_back(100.0 * (a[n] - truth));
      }
    }
  }
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  scatter_->setXRange(x.empty() ? 10.0 : std::floor(*lo - 1.0),
                      x.empty() ? 60.0 : std::ceil(*hi + 1.0));
  scatter_->setCurveData(scatter_before_, x, before);
  scatter_->setCurveData(scatter_after_, x2, after);
  scatter_->setCurveName(scatter_before_, validation ? "before (validation)" : "before (training)");
  scatter_->setCurveName(scatter_after_, validation ? "after (validation)" : "after (training)");
  scatter_->refresh();
}

}  // namespace metrack::ui
