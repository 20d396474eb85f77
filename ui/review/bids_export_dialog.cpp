#include "ui/review/bids_export_dialog.h"

#include <QDialogButtonBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QVBoxLayout>

namespace metrack::ui {

BidsExportDialog::BidsExportDialog(const QString& suggested_dir, QWidget* parent)
    : QDialog(parent) {
  setWindowTitle("Export the session as BIDS");
  folder_ = new QLineEdit(suggested_dir);
  folder_->setToolTip("The dataset's folder: a new folder, an empty one, or an earlier dataset");
  auto* browse = new QPushButton("Browse…");
  auto* folder_row = new QHBoxLayout;
  folder_row->addWidget(folder_, 1);
  folder_row->addWidget(browse);
  name_ = new QLineEdit;
  name_->setPlaceholderText("metrack export");
  authors_ = new QPlainTextEdit;
  authors_->setPlaceholderText("One author per line");
  authors_->setTabChangesFocus(true);
  authors_->setFixedHeight(authors_->fontMetrics().lineSpacing() * 4 + 12);
  problem_ = new QLabel;
  problem_->setWordWrap(true);
  problem_->setStyleSheet("color: #b00020;");

  auto* form = new QFormLayout;
  form->addRow("Folder", folder_row);
  form->addRow("Dataset name", name_);
  form->addRow("Authors", authors_);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Cancel);
  ok_ = buttons->addButton("Export", QDialogButtonBox::AcceptRole);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(problem_);
  layout->addWidget(buttons);
  setMinimumWidth(520);

  connect(browse, &QPushButton::clicked, this, &BidsExportDialog::browse);
  connect(folder_, &QLineEdit::textChanged, this, &BidsExportDialog::updateProblem);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  updateProblem();
}

QString BidsExportDialog::folder() const {
  const QString t = folder_->text().trimmed();
  return t.isEmpty() ? t : QDir::cleanPath(QFileInfo(t).absoluteFilePath());
}

QString BidsExportDialog::datasetName() const {
  return name_->text().trimmed();
}

QStringList BidsExportDialog::authors() const {
  QStringList out;
  for (const QString& line : authors_->toPlainText().split('\n')) {
    const QString a = line.trimmed();
    if (!a.isEmpty()) out << a;
  }
  return out;
}

QString BidsExportDialog::folderProblem(const QString& folder) {
  if (folder.trimmed().isEmpty()) return "Give the dataset's folder.";
  const QFileInfo fi(QDir::cleanPath(QFileInfo(folder.trimmed()).absoluteFilePath()));
  if (fi.exists()) return fi.isDir() ? QString() : fi.filePath() + " is a file, not a folder.";
  if (!QFileInfo(fi.absolutePath()).isDir())
    return "The folder " + fi.absolutePath() + " (where " + fi.fileName() +
           " would be made) does not exist.";
  return {};
}

void BidsExportDialog::browse() {
  // Qt's own dialog in save mode: a typed name that does not exist yet is
  // accepted (a directory chooser refuses it as "Directory not found").
  QFileDialog d(this, "BIDS dataset folder", QFileInfo(folder()).absolutePath());
  d.setAcceptMode(QFileDialog::AcceptSave);
  d.setFileMode(QFileDialog::AnyFile);
  d.setOptions(QFileDialog::ShowDirsOnly | QFileDialog::DontConfirmOverwrite |
               QFileDialog::DontUseNativeDialog);
  d.setLabelText(QFileDialog::FileName, "Folder");
  d.setLabelText(QFileDialog::Accept, "Choose");
  if (!folder().isEmpty()) d.selectFile(QFileInfo(folder()).fileName());
  if (d.exec() == QDialog::Accepted && !d.selectedFiles().isEmpty())
    folder_->setText(d.selectedFiles().front());
}

void BidsExportDialog::updateProblem() {
  const QString p = folderProblem(folder_->text());
  problem_->setText(p);
  problem_->setVisible(!p.isEmpty());
  ok_->setEnabled(p.isEmpty());
}

}  // namespace metrack::ui
