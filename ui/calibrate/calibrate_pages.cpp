// The calibration wizard's pages 3-6 (align, train, results, save and
// apply); pages 1-2 and the workspace's state are in calibrate_workspace.cpp.
#include <algorithm>
#include <cmath>

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFontDatabase>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QSplitter>
#include <QTableWidget>
#include <QThread>
#include <QVBoxLayout>
#include <QWizard>

#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "io/calibration_json.h"
#include "io/distances_tsv.h"
#include "io/output_file.h"
#include "io/rig_json.h"
#include "ui/calibrate/calibrate_workspace.h"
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

// ---- page 3: align ------------------------------------------------------

QWizardPage* CalibrateWorkspace::buildAlignPage() {
  auto* page = new GatedPage(this);
  page->setTitle("3  Align the references in time");
  page->setSubTitle(
      "The optical system and the audio interface have separate clocks. For every imported "
      "reference the offset is estimated from the uncalibrated distances of all pairs against "
      "the reference distances (±2 s, then to 1 ms). Check the plot; accept or give the offset. "
      "Recordings with a stored reference (the simulator's truth) need none.");
  auto* layout = new QVBoxLayout(page);
  auto* split = new QSplitter(Qt::Vertical, page);
  align_table_ = wizard::make_table(
      {"recording", "reference", "offset (ms)", "correlation", "next best", "state"}, split);
  align_table_->setObjectName("calibrationAlignment");
  align_plot_ = new PlotWidget(split);
  align_plot_->setXLabel("time (s)");
  align_plot_->setYLabel("distance (cm)");
  align_plot_->setYAuto(true, 1.0);
  align_me_ = align_plot_->addStaticCurve(QColor(40, 90, 170), "ME, uncalibrated");
  align_ref_ = align_plot_->addStaticCurve(QColor(200, 90, 20), "reference, shifted by the offset");
  align_plot_->setLegendVisible(true);
  align_plot_->setMinimumHeight(200);
  split->addWidget(align_table_);
  split->addWidget(align_plot_);
  split->setSizes({220, 600});
  align_plot_->setInteractive(true);
  align_plot_->setToolTip("Wheel: zoom, drag: pan, double-click: the first 8 s");
  auto* row = new QHBoxLayout;
  auto* estimate = new QPushButton("Estimate again", page);
  offset_ms_ = new QDoubleSpinBox(page);
  offset_ms_->setRange(-3600000.0, 3600000.0);
  offset_ms_->setDecimals(1);
  offset_ms_->setSuffix(" ms");
  auto* use = new QPushButton("Use this offset", page);
  row->addWidget(estimate);
  row->addStretch(1);
  row->addWidget(new QLabel("offset of the selected recording", page));
  row->addWidget(offset_ms_);
  row->addWidget(use);
  align_message_ = message_label(page);
  layout->addWidget(split, 1);
  layout->addLayout(row);
  layout->addWidget(align_message_);
  connect(estimate, &QPushButton::clicked, this, [this] {
    for (Entry& e : entries_)
      if (e.fields && e.fields->reference) {
        e.offset_accepted = false;
        e.alignment_message.clear();
      }
    estimateOffsets();
  });
  connect(use, &QPushButton::clicked, this, [this] {
    const int row = align_table_->currentRow();
    if (row < 0) return;
    const int index = align_table_->item(row, 0)->data(Qt::UserRole).toInt();
    setOffset(index, offset_ms_->value() / 1000.0);
  });
  connect(align_table_, &QTableWidget::currentCellChanged, this, [this] { refreshAlignPlot(); });
  page->setComplete([this] { return alignPageComplete(); });
  page->setOnEnter([this] {
    refreshAlign();
    estimateOffsets();
  });
  return page;
}

void CalibrateWorkspace::estimateOffsets() {
  if (jobs_.busy()) return;
  std::vector<std::pair<int, std::shared_ptr<io::RecordingFields>>> todo;
  for (int i = 0; i < static_cast<int>(entries_.size()); ++i) {
    Entry& e = entries_[static_cast<std::size_t>(i)];
    if (e.state == Entry::State::kLoaded && e.fields && e.fields->reference && !e.offset_accepted &&
        e.alignment_message.isEmpty())
      todo.push_back({i, e.fields});
  }
  if (todo.empty()) {
    refreshAlign();
    return;
  }
  job_kind_ = JobKind::kAlign;
  job_align_errors_ = std::make_shared<std::vector<std::pair<int, std::string>>>();
  auto errors = job_align_errors_;
  report_.reset();
  // The fields are the entries' own: the GUI reads none of them while the job
  // runs (refreshAlign waits for it).
  jobs_.start("align", [todo, errors](const io::JobContext& job) {
    for (std::size_t k = 0; k < todo.size(); ++k) {
      job.progress(static_cast<double>(k) / todo.size());
      try {
        io::align_recording(*todo[k].second);
      } catch (const std::exception& e) {
        errors->push_back({todo[k].first, e.what()});
      }
    }
  });
  show_message(align_message_, "Estimating the offsets…", false);
  refreshAlign();
}

bool CalibrateWorkspace::setOffset(int index, double offset_s) {
  if (index < 0 || index >= static_cast<int>(entries_.size()) || jobs_.busy()) return false;
  Entry& e = entries_[static_cast<std::size_t>(index)];
  if (!e.fields || !e.fields->reference) {
    message(e.title + ": its reference is stored with it (no offset to set)", true);
    return false;
  }
  try {
    io::set_reference_offset(*e.fields, offset_s);
  } catch (const std::exception& ex) {
    message(ex.what(), true);
    return false;
  }
  e.fields->alignment.reset();  // given, not estimated
  e.offset_accepted = true;
  e.alignment_message.clear();
  report_.reset();
  refreshAlign();
  return true;
}

bool CalibrateWorkspace::alignPageComplete() const {
  if (jobs_.busy()) return false;
  return std::all_of(entries_.begin(), entries_.end(), [](const Entry& e) {
    return e.state == Entry::State::kLoaded && (e.offset_accepted || !e.fields->reference);
  });
}

void CalibrateWorkspace::refreshAlign() {
  if (!align_table_) return;
  if (job_kind_ == JobKind::kAlign && jobs_.busy()) return;  // the job owns the fields now
  int rows = 0;
  align_table_->setRowCount(0);
  QStringList problems;
  for (int i = 0; i < static_cast<int>(entries_.size()); ++i) {
    const Entry& e = entries_[static_cast<std::size_t>(i)];
    if (!e.fields) continue;
    align_table_->insertRow(rows);
    align_table_->setItem(rows, 0, wizard::cell(e.title));
    align_table_->item(rows, 0)->setData(Qt::UserRole, i);
    const bool stored = e.fields->reference == nullptr;
    align_table_->setItem(
        rows, 1,
        wizard::cell(stored
                         ? QString("stored (same clock)")
                         : QFileInfo(QString::fromStdString(e.fields->reference_path)).fileName()));
    align_table_->setItem(
        rows, 2,
        wizard::cell(QString::number(1000.0 * e.fields->reference_offset_s, 'f', 1), true));
    const auto& a = e.fields->alignment;
    align_table_->setItem(rows, 3,
                          wizard::cell(a ? QString::number(a->correlation, 'f', 4) : "", true));
    align_table_->setItem(
        rows, 4, wizard::cell(a ? QString::number(a->next_best_correlation, 'f', 4) : "", true));
    QString state = stored                           ? "no alignment needed"
                    : !e.alignment_message.isEmpty() ? "refused: " + e.alignment_message
                    : !e.offset_accepted             ? "not aligned yet"
                    : a                              ? "estimated"
                                                     : "given";
    if (a && a->correlation - a->next_best_correlation < 0.002)
      state += " — ambiguous (another offset fits almost as well: check the plot)";
    align_table_->setItem(rows, 5, wizard::cell(state));
    if (!e.alignment_message.isEmpty()) {
      align_table_->item(rows, 5)->setForeground(QColor(176, 0, 32));
      problems << e.title + ": " + e.alignment_message +
                      " — give the offset by hand if you know it";
    }
    ++rows;
  }
  align_table_->resizeColumnsToContents();
  if (align_table_->currentRow() < 0 && rows > 0) align_table_->selectRow(0);
  if (!problems.isEmpty())
    show_message(align_message_, problems.join("\n"), true);
  else if (alignPageComplete())
    show_message(align_message_, "Every reference is on the audio clock.", false);
  refreshAlignPlot();
  if (!pages_.empty()) pages_[kAlignPage]->changed();
}

void CalibrateWorkspace::refreshAlignPlot() {
  if (!align_plot_ || (job_kind_ == JobKind::kAlign && jobs_.busy())) return;
  const int row = align_table_->currentRow();
  std::vector<double> t, me, ref;
  if (row >= 0 && align_table_->item(row, 0)) {
    const int index = align_table_->item(row, 0)->data(Qt::UserRole).toInt();
    const Entry& e = entries_[static_cast<std::size_t>(index)];
    const std::string pair = io::most_moving_pair(*e.fields);
    if (const io::PairSeries* p = e.fields->find(pair)) {
      const std::vector<double> d = io::pair_distances(*p, nullptr);
      // At most ~4000 points: the plot shows the shape, not every frame.
      const std::size_t step = std::max<std::size_t>(1, p->time_s.size() / 4000);
      for (std::size_t n = 0; n < p->time_s.size(); n += step) {
        t.push_back(p->time_s[n]);
        me.push_back(100.0 * d[n]);
        ref.push_back(n < p->truth_m.size() ? 100.0 * p->truth_m[n] : std::nan(""));
      }
      align_plot_->setCurveName(align_me_,
                                QString("%1, ME uncalibrated").arg(QString::fromStdString(pair)));
      offset_ms_->setValue(1000.0 * e.fields->reference_offset_s);
    }
  }
  // The first seconds: enough strides to judge the offset by eye (zoom for more).
  align_plot_->setXRange(t.empty() ? 0.0 : t.front(),
                         t.empty() ? 1.0 : std::min(t.back(), t.front() + 8.0));
  align_plot_->setCurveData(align_me_, t, me);
  align_plot_->setCurveData(align_ref_, t, ref);
  align_plot_->refresh();
}

// ---- page 4: train ------------------------------------------------------

QWizardPage* CalibrateWorkspace::buildTrainPage() {
  auto* page = new GatedPage(this);
  page->setTitle("4  Train");
  page->setSubTitle(
      "27 weights per pair (paper eq. 9-14). The paper's gradient descent is exactly as "
      "published (up to 2000 iterations); Levenberg-Marquardt reaches the same minimum in a "
      "fraction of the time. Cancel keeps the best weights found so far.");
  auto* layout = new QVBoxLayout(page);
  auto* form_row = new QHBoxLayout;
  method_ = new QComboBox(page);
  method_->addItem("Levenberg–Marquardt (fast)", "lm");
  method_->addItem("the paper's gradient descent", "paper-gd");
  estimator_ = new QComboBox(page);
  estimator_->setObjectName("calibrationEstimator");
  estimator_->addItem("the paper's", "paper");
  estimator_->addItem("precise (slope fit, smoothed)", "precise");
  estimator_->setToolTip(
      "precise: each pair's ratios smoothed zero-phase below 8 Hz before training (as metrack "
      "process --estimator precise). Its calibration applies with metrack process, not live.");
  threads_ = new QSpinBox(page);
  threads_->setRange(1, 64);
  threads_->setValue(std::max(1, QThread::idealThreadCount()));
  max_distance_ = new QDoubleSpinBox(page);
  max_distance_->setRange(0.05, 2.0);
  max_distance_->setSingleStep(0.05);
  max_distance_->setValue(0.6);
  max_distance_->setSuffix(" m");
  train_button_ = new QPushButton("Train", page);
  train_button_->setObjectName("calibrationTrain");
  cancel_button_ = new QPushButton("Cancel", page);
  cancel_button_->setEnabled(false);
  form_row->addWidget(new QLabel("method", page));
  form_row->addWidget(method_);
  form_row->addWidget(new QLabel("estimator", page));
  form_row->addWidget(estimator_);
  form_row->addWidget(new QLabel("threads", page));
  form_row->addWidget(threads_);
  form_row->addWidget(new QLabel("range", page));
  form_row->addWidget(max_distance_);
  form_row->addWidget(train_button_);
  form_row->addWidget(cancel_button_);
  form_row->addStretch(1);
  train_progress_ = new QProgressBar(page);
  train_progress_->setRange(0, 100);
  auto* split = new QSplitter(Qt::Horizontal, page);
  train_table_ = wizard::make_table({"pair", "iterations", "RMS error (mm)", "state"}, split);
  cost_plot_ = new PlotWidget(split);
  cost_plot_->setXLabel("iteration");
  cost_plot_->setYLabel("RMS error on the training data (mm)");
  cost_plot_->setLogY(true);
  cost_plot_->setYAuto(true);
  cost_plot_->setLegendVisible(true);
  split->addWidget(train_table_);
  split->addWidget(cost_plot_);
  split->setSizes({480, 1000});
  train_message_ = message_label(page);
  layout->addLayout(form_row);
  layout->addWidget(train_progress_);
  layout->addWidget(split, 1);
  layout->addWidget(train_message_);
  connect(train_button_, &QPushButton::clicked, this, [this] {
    startTraining(method_->currentData().toString(), threads_->value(), max_distance_->value(),
                  estimator_->currentData().toString());
  });
  connect(cancel_button_, &QPushButton::clicked, this, [this] { cancelTraining(); });
  page->setComplete([this] { return report_.has_value() && !jobs_.busy(); });
  page->setOnEnter([this] { refreshTrain(); });
  return page;
}

bool CalibrateWorkspace::startTraining(const QString& method, int threads, double max_distance_m,
                                       const QString& estimator) {
  if (jobs_.busy()) {
    message("Wait for the current job", true);
    return false;
  }
  const auto train = loaded(false);
  const auto validate = loaded(true);
  if (train.empty() || !rig_) {
    message("No training recording is loaded (page 2)", true);
    return false;
  }
  const std::string estimator_name = estimator.toStdString();
  try {
    estimator::parse_estimator(estimator_name, "estimator");
  } catch (const std::exception& e) {
    message(e.what(), true);
    return false;
  }
  if (method_) {
    method_->setCurrentIndex(std::max(0, method_->findData(method)));
    estimator_->setCurrentIndex(std::max(0, estimator_->findData(estimator)));
    threads_->setValue(threads);
    max_distance_->setValue(max_distance_m);
  }
  train_options_ = {};
  train_options_.method = method.toStdString();
  train_options_.threads = threads;
  train_options_.max_distance_m = max_distance_m;
  cost_log_ = std::make_shared<CostLog>();
  auto log = cost_log_;
  train_options_.on_iteration = [log](const std::string& pair, int, double cost_m2) {
    const std::lock_guard lock(log->mutex);
    log->cost_m2[pair].push_back(cost_m2);
  };
  // The recordings stay alive while the job reads them (shared_ptr copies);
  // the precise estimator smooths copies of them in the job.
  auto fields = std::make_shared<TrainedFields>();
  for (const Entry& e : entries_)
    if (e.state == Entry::State::kLoaded && e.fields)
      (e.validation ? fields->validate : fields->train).push_back(e.fields);
  job_kind_ = JobKind::kTrain;
  job_report_ = std::make_shared<std::optional<io::CalibrateReport>>();
  job_fields_ = fields;
  auto out = job_report_;
  const io::TrainOptions options = train_options_;
  const std::string fingerprint = rig_fingerprint(*rig_);
  report_.reset();
  trained_ = {};
  jobs_.start("train",
              [fields, estimator_name, options, fingerprint, out](const io::JobContext& job) {
                std::vector<const io::RecordingFields*> tr, va;
                for (auto* list : {&fields->train, &fields->validate})
                  for (auto& f : *list) {
                    if (estimator_name != f->estimator) {
                      auto copy = std::make_shared<io::RecordingFields>(*f);
                      io::apply_estimator(*copy, estimator_name);
                      f = std::move(copy);
                    }
                    (list == &fields->train ? tr : va).push_back(f.get());
                  }
                *out = io::calibrate_recordings(tr, va, options, fingerprint, job);
              });
  cost_plot_->setYAuto(true);
  message(QString("Training %1 pairs (%2)…").arg(io::pair_names(*rig_).size()).arg(method));
  refreshTrain();
  for (GatedPage* p : pages_) p->changed();
  return true;
}

void CalibrateWorkspace::cancelTraining() {
  if (job_kind_ == JobKind::kTrain && jobs_.busy()) {
    jobs_.cancel();
    message("Cancelling: each pair keeps its best weights so far…");
  }
}

void CalibrateWorkspace::refreshTrain() {
  if (!train_table_ || !rig_) return;
  const bool training = job_kind_ == JobKind::kTrain && jobs_.busy();
  train_button_->setEnabled(!jobs_.busy());
  cancel_button_->setEnabled(training);
  if (!training && report_) train_progress_->setValue(100);
  std::map<std::string, std::vector<double>> costs;
  if (cost_log_) {
    const std::lock_guard lock(cost_log_->mutex);
    costs = cost_log_->cost_m2;
  }
  const auto names = io::pair_names(*rig_);
  train_table_->setRowCount(static_cast<int>(names.size()));
  static const QColor kColors[] = {
      QColor(31, 119, 180),  QColor(255, 127, 14), QColor(44, 160, 44),   QColor(214, 39, 40),
      QColor(148, 103, 189), QColor(140, 86, 75),  QColor(227, 119, 194), QColor(127, 127, 127)};
  double iterations_max = 1.0;
  for (int i = 0; i < static_cast<int>(names.size()); ++i) {
    const std::string& name = names[static_cast<std::size_t>(i)];
    const auto it = costs.find(name);
    const std::vector<double>* c = it == costs.end() ? nullptr : &it->second;
    QString state = training ? (c ? "training" : "waiting") : "";
    if (report_) {
      const auto p = report_->calibration.pairs.find(name);
      state = p == report_->calibration.pairs.end() ? "left uncalibrated (too few samples)"
                                                    : QString::fromStdString(p->second.stop_reason);
    }
    train_table_->setItem(i, 0, wizard::cell(QString::fromStdString(name)));
    train_table_->setItem(i, 1, wizard::cell(c ? QString::number(c->size()) : "", true));
    train_table_->setItem(
        i, 2,
        wizard::cell(c && !c->empty() ? QString::number(1000.0 * std::sqrt(c->back()), 'f', 3) : "",
                     true));
    train_table_->setItem(i, 3, wizard::cell(state));
    if (!cost_curves_.count(name)) {
      cost_curves_[name] = cost_plot_->addStaticCurve(kColors[i % 8], QString::fromStdString(name));
    }
    std::vector<double> x, y;
    if (c) {
      // A few hundred points of each curve are enough to see it fall.
      const std::size_t step = std::max<std::size_t>(1, c->size() / 400);
      for (std::size_t n = 0; n < c->size(); n += step) {
        x.push_back(static_cast<double>(n + 1));
        y.push_back(1000.0 * std::sqrt((*c)[n]));
      }
      if (!c->empty() && (c->size() - 1) % step != 0) {
        x.push_back(static_cast<double>(c->size()));
        y.push_back(1000.0 * std::sqrt(c->back()));
      }
      iterations_max = std::max(iterations_max, static_cast<double>(c->size()));
    }
    cost_plot_->setCurveData(cost_curves_[name], x, y);
  }
  train_table_->resizeColumnsToContents();
  cost_plot_->setXRange(1.0, iterations_max);
  cost_plot_->refresh();
  if (report_ && !training) {
    QStringList lines;
    lines << (report_->cancelled ? "Cancelled: the weights are the best found so far."
                                 : QString("Trained %1 of %2 pairs.")
                                       .arg(report_->calibration.pairs.size())
                                       .arg(names.size()));
    for (const auto& w : report_->warnings) lines << QString::fromStdString(w);
    show_message(train_message_, lines.join("\n"), false);
  }
  if (!pages_.empty()) pages_[kTrainPage]->changed();
}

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

// ---- page 6: save and apply ---------------------------------------------

QWizardPage* CalibrateWorkspace::buildSavePage() {
  auto* page = new GatedPage(this);
  page->setTitle("6  Save and apply");
  page->setSubTitle(
      "The calibration JSON is what `metrack process --calibration`, `record` and the Live "
      "workspace apply. The calibration set (HDF5) keeps what it was trained on — each "
      "recording's file name and SHA-256, the offsets, every frame's field ratios and reference "
      "distance, the tables — so it can be audited or retrained (`metrack calibrate --set`).");
  auto* layout = new QVBoxLayout(page);
  auto* form = new QFormLayout;
  calibration_path_ = new QLineEdit(page);
  set_path_ = new QLineEdit(page);
  set_path_->setPlaceholderText("empty: no calibration set");
  operator_ = new QLineEdit(page);
  replace_ = new QCheckBox("Replace existing files", page);
  const auto with_browse = [this, page](QLineEdit* edit, const QString& filter) {
    auto* row = new QHBoxLayout;
    auto* browse = new QPushButton("Browse…", page);
    row->addWidget(edit, 1);
    row->addWidget(browse);
    connect(browse, &QPushButton::clicked, this, [this, edit, filter] {
      const QString p = QFileDialog::getSaveFileName(this, "Save as", edit->text(), filter, nullptr,
                                                     QFileDialog::DontConfirmOverwrite);
      if (!p.isEmpty()) edit->setText(p);
    });
    return row;
  };
  form->addRow("Calibration JSON", with_browse(calibration_path_, "calibration (*.json)"));
  form->addRow("Calibration set", with_browse(set_path_, "calibration set (*.h5)"));
  form->addRow("Operator", operator_);
  form->addRow("", replace_);
  auto* row = new QHBoxLayout;
  auto* save_button = new QPushButton("Save", page);
  save_button->setObjectName("calibrationSave");
  apply_button_ = new QPushButton("Apply to the live source", page);
  apply_button_->setEnabled(false);
  row->addWidget(save_button);
  row->addWidget(apply_button_);
  row->addStretch(1);
  save_message_ = message_label(page);
  auto* summary = new QPlainTextEdit(page);
  summary->setObjectName("calibrationSummary");
  summary->setReadOnly(true);
  summary->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
  layout->addLayout(form);
  layout->addLayout(row);
  layout->addWidget(new QLabel("What is saved", page));
  layout->addWidget(summary, 1);
  layout->addWidget(save_message_);
  connect(save_button, &QPushButton::clicked, this, [this] {
    save(calibration_path_->text().trimmed(), set_path_->text().trimmed(), operator_->text(),
         replace_->isChecked());
  });
  connect(apply_button_, &QPushButton::clicked, this, [this] { applyCalibration(); });
  page->setOnEnter([this, summary] {
    summary->setPlainText(saveSummary());
    if (calibration_path_->text().isEmpty())
      calibration_path_->setText(QDir(folder_).filePath("calibration.json"));
    if (set_path_->text().isEmpty())
      set_path_->setText(QDir(folder_).filePath("calibration-set.h5"));
  });
  return page;
}

QString CalibrateWorkspace::saveSummary() const {
  if (!report_) return {};
  QStringList lines;
  const auto& cal = report_->calibration;
  lines << QString("calibration: %1, range %2 m, %3 pairs%4")
               .arg(QString::fromStdString(cal.method))
               .arg(cal.max_distance_m, 0, 'f', 2)
               .arg(cal.pairs.size())
               .arg(report_->cancelled ? " (cancelled: the best weights found)" : "");
  const auto line = [&](const char* what, const std::vector<io::PairEvaluation>& evals) {
    if (evals.empty()) return;
    const auto b = io::summarize(evals, false), a = io::summarize(evals, true);
    lines << QString("%1 mean MAE %2 cm -> %3 cm, max %4 cm -> %5 cm")
                 .arg(what, cm(b.mean_m), cm(a.mean_m), cm(b.max_m), cm(a.max_m));
  };
  line("training:  ", report_->training);
  line("validation:", report_->validation);
  lines << ""
        << "recordings:";
  for (const Entry& e : entries_) {
    if (!e.fields) continue;
    lines << QString("  %1  %2  %3 s  reference offset %4 ms (%5)")
                 .arg(e.validation ? "validation" : "training  ", e.title.leftJustified(34))
                 .arg(e.fields->duration_s, 6, 'f', 1)
                 .arg(1000.0 * e.fields->reference_offset_s, 0, 'f', 1)
                 .arg(QString::fromStdString(io::alignment_name(*e.fields)));
  }
  lines << ""
        << "The calibration set also stores each recording's SHA-256, every frame's field "
           "ratios and reference distances, the element phases and the cost curves.";
  return lines.join("\n");
}

bool CalibrateWorkspace::save(const QString& calibration_path, const QString& set_path,
                              const QString& operator_name, bool replace) {
  if (!report_ || !rig_) {
    message("Nothing trained yet (page 4)", true);
    return false;
  }
  if (calibration_path.isEmpty()) {
    message("Give the calibration JSON's path", true);
    return false;
  }
  // Every recording's files are inputs that no output may replace.
  std::vector<std::string> inputs;
  if (!simulated_) inputs.push_back(source_options_.rig_path);
  for (const Entry& e : entries_) {
    const auto files = io::spec_files(e.spec.toStdString(), source_options_.rig_path);
    inputs.insert(inputs.end(), files.begin(), files.end());
  }
  try {
    QDir().mkpath(QFileInfo(calibration_path).path());
    io::OutputFile json(calibration_path.toStdString(), inputs, replace, io::FileKind::kJson,
                        "the calibration");
    std::optional<io::OutputFile> set;
    if (!set_path.isEmpty()) {
      if (io::same_path(set_path.toStdString(), calibration_path.toStdString()))
        throw Error("the calibration and its set need different names");
      set.emplace(set_path.toStdString(), inputs, replace, io::FileKind::kSession,
                  "the calibration set");
    }
    io::write_text(json, io::calibration_text(report_->calibration));
    if (set) {
      const auto train = trained(false), validate = trained(true);
      io::write_calibration_set(
          set->temp_path(),
          io::make_calibration_set(*report_, train, validate, train_options_, io::rig_text(*rig_),
                                   operator_name.toStdString()));
    }
    // Both complete under temporary names before either is renamed.
    json.commit();
    if (set) set->commit();
  } catch (const std::exception& e) {
    message(e.what(), true);
    return false;
  }
  saved_calibration_ = calibration_path;
  if (calibration_path_) {
    calibration_path_->setText(calibration_path);
    set_path_->setText(set_path);
    operator_->setText(operator_name);
  }
  saved_estimator_ = report_->calibration.estimator;
  if (apply_button_) apply_button_->setEnabled(true);
  message(set_path.isEmpty() ? QString("Saved %1").arg(calibration_path)
                             : QString("Saved %1 and %2").arg(calibration_path, set_path));
  return true;
}

bool CalibrateWorkspace::applyCalibration() {
  if (saved_calibration_.isEmpty()) {
    message("Save the calibration first", true);
    return false;
  }
  emit calibrationApplied(saved_calibration_);
  message(QString("%1 applied: the Live workspace runs with it, with the %2 estimator")
              .arg(saved_calibration_, QString::fromStdString(saved_estimator_)));
  return true;
}

}  // namespace metrack::ui
