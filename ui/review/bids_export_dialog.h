#pragma once
// Review's "Export BIDS…" dialog
// (docs/user/review-and-export.md#walkthrough-send-results-to-a-clinician): the dataset's folder
// (typed, or picked with Browse; a new folder is fine, its parent must exist), the dataset's name
// and its authors, one per line, for dataset_description.json (io::BidsExportOptions::dataset_name,
// authors; the CLI's `export --bids --name --authors`).
//
// The dialog only collects and checks these; whether a non-empty folder may
// be written to is asked by the workspace afterwards (replacing needs an
// explicit yes), and the export runs there.
#include <QDialog>
#include <QString>
#include <QStringList>

class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QPushButton;

namespace metrack::ui {

class BidsExportDialog : public QDialog {
  Q_OBJECT
 public:
  // suggested_dir: the folder field's initial text.
  explicit BidsExportDialog(const QString& suggested_dir, QWidget* parent = nullptr);

  QString folder() const;       // trimmed, absolute
  QString datasetName() const;  // trimmed; empty = io's default name
  QStringList authors() const;  // one per non-empty line, trimmed

  // Empty when the folder can be a dataset folder: an existing folder, or a
  // new one whose parent folder exists. Otherwise why not, naming the path.
  static QString folderProblem(const QString& folder);

  QLineEdit* folderEdit() const { return folder_; }
  QLineEdit* nameEdit() const { return name_; }
  QPlainTextEdit* authorsEdit() const { return authors_; }
  QPushButton* exportButton() const { return ok_; }
  QLabel* problemLabel() const { return problem_; }

 private:
  void browse();
  void updateProblem();

  QLineEdit* folder_ = nullptr;
  QLineEdit* name_ = nullptr;
  QPlainTextEdit* authors_ = nullptr;
  QLabel* problem_ = nullptr;
  QPushButton* ok_ = nullptr;
};

}  // namespace metrack::ui
