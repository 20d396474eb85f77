// The calibration wizard's page 1, rig and reference (calibrate_workspace.h).
#include "ui/calibrate/calibrate_workspace.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <QCheckBox>
#include <QComboBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSpinBox>
#include <QVBoxLayout>

#include "core/error.h"
#include "io/distances_tsv.h"
#include "io/rig_json.h"
#include "ui/calibrate/gated_page.h"
#include "ui/calibrate/wizard_widgets.h"
#include "ui/plots/plot_widget.h"

namespace metrack::ui {

namespace {

using wizard::message_label;
using wizard::show_message;

}  // namespace

// ---- page 1: rig and reference ------------------------------------------

QWizardPage* CalibrateWorkspace::buildRigPage() {
  auto* page = new GatedPage(this);
  page->setTitle("1  Rig and reference");
  page->setSubTitle(
      "The rig to calibrate, and where the reference distances come from: the simulated rig's "
      "own truth, or the optical motion-capture system's reference files (one per recording).");
  auto* layout = new QVBoxLayout(page);
  sim_radio_ = new QRadioButton("Simulated rig — the simulator's truth is the reference", page);
  // The second half as the tooltip: the whole line did not fit a 1024 px screen.
  file_radio_ = new QRadioButton("Rig file — an audio interface records; optical references",
                                 page);
  file_radio_->setToolTip(
      "The optical reference files (reference TSV) are imported after each recording");
  sim_radio_->setChecked(true);
  auto* sim_box = new QGroupBox("Simulated rig", page);
  auto* sim_form = new QFormLayout(sim_box);
  imperfections_ = new QComboBox(sim_box);
  imperfections_->addItems({"default", "noise-only", "none"});
  imperfections_->setToolTip(
      "default: the hardware imperfections the calibration corrects; noise-only: ideal "
      "hardware with sensor noise; none: ideal");
  rig_seed_ = new QSpinBox(sim_box);
  rig_seed_->setRange(1, 1000000);
  fast_ = new QCheckBox("Faster than real time", sim_box);
  fast_->setToolTip(
      "The simulated rig runs as fast as the engine takes it (a 20 s recording in "
      "about a second)");
  sim_form->addRow("Hardware", imperfections_);
  sim_form->addRow("Rig seed", rig_seed_);
  sim_form->addRow("", fast_);
  auto* file_box = new QGroupBox("Rig file", page);
  auto* file_form = new QFormLayout(file_box);
  auto* rig_row = new QHBoxLayout;
  rig_path_ = new QLineEdit(file_box);
  rig_path_->setPlaceholderText("rig.json");
  auto* browse = new QPushButton("Browse…", file_box);
  rig_row->addWidget(rig_path_, 1);
  rig_row->addWidget(browse);
  device_ = new QLineEdit(file_box);
  device_->setPlaceholderText("audio interface (part of its name; empty = none, files only)");
  file_form->addRow("Rig", rig_row);
  file_form->addRow("Record from", device_);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString p = QFileDialog::getOpenFileName(this, "Rig", {}, "rig (*.json)");
    if (!p.isEmpty()) rig_path_->setText(p);
  });
  auto* folder_box = new QGroupBox("Recordings folder", page);
  auto* folder_row = new QHBoxLayout(folder_box);
  folder_edit_ = new QLineEdit(folder_, folder_box);
  folder_edit_->setToolTip(
      "Sessions recorded in the wizard, and by default the calibration and "
      "its calibration set, go here (never over an existing file)");
  folder_row->addWidget(folder_edit_);
  rig_message_ = message_label(page);
  layout->addWidget(sim_radio_);
  layout->addWidget(sim_box);
  layout->addWidget(file_radio_);
  layout->addWidget(file_box);
  layout->addWidget(folder_box);
  layout->addStretch(1);
  layout->addWidget(rig_message_);
  const auto update = [this, sim_box, file_box] {
    sim_box->setEnabled(sim_radio_->isChecked());
    file_box->setEnabled(file_radio_->isChecked());
  };
  connect(sim_radio_, &QRadioButton::toggled, this, update);
  update();
  page->setValidate([this] { return applyRigPage(); });
  return page;
}

bool CalibrateWorkspace::applyRigPage() {
  setRecordFolder(folder_edit_->text().trimmed());
  if (sim_radio_->isChecked())
    return useSimulatedRig(imperfections_->currentText(), rig_seed_->value(), fast_->isChecked());
  return useRigFile(rig_path_->text().trimmed(), device_->text().trimmed());
}

void CalibrateWorkspace::setRecordFolder(const QString& folder) {
  if (folder.isEmpty()) return;
  folder_ = folder;
  if (folder_edit_) folder_edit_->setText(folder);
}

bool CalibrateWorkspace::useSimulatedRig(const QString& imperfections, int rig_seed, bool fast) {
  if (acquisition_.recording()) {
    message("a recording is in progress", true);
    return false;
  }
  io::SourceOptions o;
  o.kind = io::SourceKind::kSimulated;
  o.simulation.imperfections = imperfections.toStdString();
  o.simulation.rig_seed = static_cast<std::uint64_t>(rig_seed);
  o.simulation.duration_s = 24 * 3600.0;
  o.fast = fast;
  try {
    acquisition_.open(o, "");
  } catch (const std::exception& e) {
    message(QString("The simulated rig cannot start: %1").arg(e.what()), true);
    return false;
  }
  const std::string fingerprint = rig_fingerprint(acquisition_.source().rig);
  if (rig_ && rig_fingerprint(*rig_) != fingerprint && !entries_.empty())
    message("Another rig: recordings of the previous one will be refused", true);
  rig_ = acquisition_.source().rig;
  source_options_ = o;
  simulated_ = true;
  has_live_source_ = true;
  if (sim_radio_) {
    sim_radio_->setChecked(true);
    imperfections_->setCurrentText(imperfections);
    rig_seed_->setValue(rig_seed);
    fast_->setChecked(fast);
  }
  refreshAll();
  return true;
}

bool CalibrateWorkspace::useRigFile(const QString& path, const QString& audio_device) {
  if (acquisition_.recording()) {
    message("a recording is in progress", true);
    return false;
  }
  if (path.isEmpty()) {
    message("Choose the rig file (rig.json) of the rig to calibrate", true);
    return false;
  }
  try {
    rig_ = io::read_rig_file(path.toStdString());
  } catch (const std::exception& e) {
    message(e.what(), true);
    return false;
  }
  acquisition_.stop();
  simulated_ = false;
  has_live_source_ = !audio_device.isEmpty();
  source_options_ = {};
  source_options_.kind = io::SourceKind::kAudioInterface;
  source_options_.device_name = audio_device.toStdString();
  source_options_.rig_path = path.toStdString();
  if (file_radio_) {
    file_radio_->setChecked(true);
    rig_path_->setText(path);
    device_->setText(audio_device);
  }
  refreshAll();
  return true;
}

}  // namespace metrack::ui
