// The calibration wizard's page 6, save and apply (calibrate_workspace.h).
#include "ui/calibrate/calibrate_workspace.h"

#include <algorithm>
#include <cmath>

#include <QCheckBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFontDatabase>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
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

// ---- page 6: save and apply ---------------------------------------------

QWizardPage* CalibrateWorkspace::buildSavePage() {
  auto* page = new GatedPage(this);
  page->setTitle("6  Save and apply");
  page->setSubTitle(
      "The calibration JSON is what `metrack process --calibration`, `record` and Live apply. "
      "The calibration set (HDF5) keeps what it was trained on (files and SHA-256, offsets, "
      "every frame's ratios and reference) for audits and retraining (`metrack calibrate --set`).");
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
