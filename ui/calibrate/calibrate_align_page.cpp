// The calibration wizard's page 3, align (calibrate_workspace.h).
#include "ui/calibrate/calibrate_workspace.h"

#include <algorithm>
#include <cmath>

#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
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

}  // namespace

// ---- page 3: align ------------------------------------------------------

QWizardPage* CalibrateWorkspace::buildAlignPage() {
  auto* page = new GatedPage(this);
  page->setTitle("3  Align the references in time");
  page->setSubTitle(
      "The optical system and the audio interface have separate clocks: each imported "
      "reference's offset is estimated from all pairs' uncalibrated distances (±2 s, then to "
      "1 ms). Check the plot, then accept or give the offset; a stored reference needs none.");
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
        wizard::cell(e.fields->reference_from_lsl ? QString("stored, from LSL time stamps")
                     : stored
                         ? QString("stored (same clock)")
                         : QFileInfo(QString::fromStdString(e.fields->reference_path)).fileName()));
    align_table_->setItem(
        rows, 2,
        wizard::cell(QString::number(1000.0 * e.fields->reference_offset_s, 'f', 1), true));
    // An LSL reference: the time stamps aligned it; the cross-correlation check's
    // figures fill the columns, its offset is the disagreement (decision 0042).
    const auto& a = e.fields->reference_from_lsl ? e.fields->lsl_check : e.fields->alignment;
    align_table_->setItem(rows, 3,
                          wizard::cell(a ? QString::number(a->correlation, 'f', 4) : "", true));
    align_table_->setItem(
        rows, 4, wizard::cell(a ? QString::number(a->next_best_correlation, 'f', 4) : "", true));
    QString state = e.fields->reference_from_lsl
                        ? (a ? QString("LSL time stamps; cross-correlation disagrees by %1 ms")
                                   .arg(1000.0 * a->offset_s, 0, 'f', 1)
                             : "LSL time stamps; no cross-correlation check: " +
                                   QString::fromStdString(e.fields->lsl_check_error))
                    : stored                         ? "no alignment needed"
                    : !e.alignment_message.isEmpty() ? "refused: " + e.alignment_message
                    : !e.offset_accepted             ? "not aligned yet"
                    : a                              ? "estimated"
                                                     : "given";
    if (a && !e.fields->reference_from_lsl && a->correlation - a->next_best_correlation < 0.002)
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

}  // namespace metrack::ui
