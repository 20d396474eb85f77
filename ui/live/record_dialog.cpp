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
