// The calibration wizard's page 4, train (calibrate_workspace.h).
#include "ui/calibrate/calibrate_workspace.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QSplitter>
#include <QTableWidget>
#include <QThread>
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

// Why a pair's training stopped, in words: the report's key
// (core/calibration/fit_result.h to_string) is for files, not for people.
QString stop_reason_text(const std::string& key) {
  if (key == "converged") return "converged";
  if (key == "max_iterations") return "stopped at the iteration limit";
  if (key == "line_search_failed") return "stopped: no step lowered the error";
  if (key == "cancelled") return "cancelled (best weights kept)";
  return QString::fromStdString(key);
}

}  // namespace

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
  method_->setObjectName("calibrationMethod");
  // The default is metrack calibrate's (io::TrainOptions): the paper's descent
  // generalizes better to poses outside the training (docs/results/accuracy.md).
  method_->addItem("the paper's gradient descent (default)", "paper-gd");
  method_->addItem("Levenberg–Marquardt (fast)", "lm");
  method_->setCurrentIndex(method_->findData(QString::fromStdString(io::TrainOptions{}.method)));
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
  form_row->addStretch(1);
  // Two rows: in one, the controls needed ~990 px (decision 0043).
  auto* run_row = new QHBoxLayout;
  run_row->addWidget(new QLabel("threads", page));
  run_row->addWidget(threads_);
  run_row->addWidget(new QLabel("range", page));
  run_row->addWidget(max_distance_);
  run_row->addWidget(train_button_);
  run_row->addWidget(cancel_button_);
  run_row->addStretch(1);
  train_progress_ = new QProgressBar(page);
  train_progress_->setRange(0, 100);
  auto* split = new QSplitter(Qt::Horizontal, page);
  train_table_ = wizard::make_table({"pair", "iterations", "RMS error (mm)", "state"}, split);
  train_table_->setObjectName("calibrationTrainTable");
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
  layout->addLayout(run_row);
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
                                                    : stop_reason_text(p->second.stop_reason);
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

}  // namespace metrack::ui
