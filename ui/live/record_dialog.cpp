#include "ui/live/record_dialog.h"

#include <QDialogButtonBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QVBoxLayout>

#include <algorithm>

#include "io/record/session_record.h"

namespace metrack::ui {

RecordDialog::RecordDialog(const QString& folder, QWidget* parent) : QDialog(parent) {
  setWindowTitle("Record a session");
  auto* v = new QVBoxLayout(this);
  auto* intro = new QLabel(
      "The session (rig, metadata, raw samples, per-frame distances, currents, events) is written "
      "to an HDF5 file while recording and flushed every half second. Existing files are never overwritten.",
      this);
  intro->setWordWrap(true);
  v->addWidget(intro);
  auto* form = new QFormLayout();
  folder_ = new QLineEdit(folder, this);
  folder_->setObjectName("recordFolder");
  auto* browse = new QPushButton("Browse…", this);
  auto* fr = new QHBoxLayout();
  fr->addWidget(folder_, 1);
  fr->addWidget(browse);
  form->addRow("Folder:", fr);
  name_ = new QLineEdit(proposeName(folder, QDateTime::currentDateTime()), this);
  name_->setObjectName("recordName");
  form->addRow("File name:", name_);
  subject_ = new QLineEdit(this);
  subject_->setObjectName("recordSubject");
  subject_->setPlaceholderText("e.g. P07 (pseudonymised)");
  form->addRow("Subject:", subject_);
  task_ = new QLineEdit(this);
  task_->setObjectName("recordTask");
  task_->setPlaceholderText("e.g. treadmill 1.0 m/s");
  form->addRow("Task:", task_);
  operator_ = new QLineEdit(this);
  operator_->setObjectName("recordOperator");
  form->addRow("Operator:", operator_);
  notes_ = new QPlainTextEdit(this);
  notes_->setObjectName("recordNotes");
  notes_->setPlaceholderText("Anything the analysis should know: sensor placement, shoes, incidents…");
  notes_->setMinimumHeight(90);
  form->addRow("Notes:", notes_);
  raw_ = new QCheckBox("record raw samples (needed for replay and re-processing)", this);
  raw_->setChecked(true);
  form->addRow("", raw_);
  all_channels_ =
      new QCheckBox("store every channel of the device (default: the rig's channels)", this);
  all_channels_->setObjectName("recordAllChannels");
  form->addRow("", all_channels_);
  rate_ = new QLabel(this);
  rate_->setObjectName("recordDataRate");
  form->addRow("Data rate:", rate_);
  connect(raw_, &QCheckBox::toggled, this, &RecordDialog::updateRate);
  connect(all_channels_, &QCheckBox::toggled, this, &RecordDialog::updateRate);
  v->addLayout(form);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  buttons->button(QDialogButtonBox::Ok)->setText("Start recording");
  v->addWidget(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &RecordDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &RecordDialog::reject);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString d = QFileDialog::getExistingDirectory(this, "Session folder", folder_->text());
    if (d.isEmpty()) return;
    folder_->setText(d);
    name_->setText(proposeName(d, QDateTime::currentDateTime()));
  });
  resize(560, sizeHint().height());
}

void RecordDialog::setChannels(const Rig& rig, int device_channels) {
  rig_ = rig;
  device_channels_ = std::max(device_channels, rig.required_input_channels());
  updateRate();
}

void RecordDialog::updateRate() {
  all_channels_->setEnabled(raw_->isChecked());
  if (!raw_->isChecked()) {
    rate_->setText("no raw samples: only the per-frame results (< 0.2 MB/s)");
    return;
  }
  if (!rig_) {
    rate_->setText("raw samples of the rig's channels");
    return;
  }
  const int stored = io::stored_input_channels(*rig_, device_channels_, allChannels());
  const double mb_s = io::raw_data_rate_mb_per_s(*rig_, stored);
  rate_->setText(QString("%1 MB/s of raw samples (%2 GB per hour): %3 of the device's %4 channels")
                     .arg(mb_s, 0, 'f', 1)
                     .arg(mb_s * 3600.0 / 1000.0, 0, 'f', 1)
                     .arg(stored)
                     .arg(device_channels_));
}

QString RecordDialog::proposeName(const QString& folder, const QDateTime& when) {
  const QString base = "session-" + when.toString("yyyyMMdd-HHmmss");
  QString name = base + ".h5";
  for (int k = 2; QFileInfo::exists(QDir(folder).filePath(name)); ++k) name = QString("%1-%2.h5").arg(base).arg(k);
  return name;
}

QString RecordDialog::path() const {
  QString name = name_->text().trimmed();
  if (!name.endsWith(".h5", Qt::CaseInsensitive)) name += ".h5";
  return QDir(folder_->text()).filePath(name);
}

QString RecordDialog::problem() const {
  const QString name = name_->text().trimmed();
  if (name.isEmpty()) return "Give the session a file name.";
  if (name.contains('/')) return "The file name must not contain '/': choose the folder above.";
  if (!QFileInfo(folder_->text()).isDir()) return QString("The folder %1 does not exist.").arg(folder_->text());
  if (QFileInfo::exists(path()))
    return QString("%1 already exists. Sessions are never overwritten: choose another name.").arg(path());
  return {};
}

io::SessionMetadata RecordDialog::metadata() const {
  io::SessionMetadata m;
  m.subject = subject_->text().trimmed().toStdString();
  m.task = task_->text().trimmed().toStdString();
  m.operator_name = operator_->text().trimmed().toStdString();
  m.notes = notes_->toPlainText().toStdString();
  return m;
}

void RecordDialog::setRemembered(const io::SessionMetadata& last) {
  subject_->setText(QString::fromStdString(last.subject));
  task_->setText(QString::fromStdString(last.task));
  operator_->setText(QString::fromStdString(last.operator_name));
}

void RecordDialog::accept() {
  const QString why = problem();
  if (!why.isEmpty()) {
    QMessageBox::warning(this, "Record", why);
    return;
  }
  QDialog::accept();
}

}  // namespace metrack::ui
