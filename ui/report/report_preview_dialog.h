#pragma once
// The clinician report's preview (docs/user/review-and-export.md): its pages as the PDF will show
// them (drawn by paint_report_page() into images), with "Save PDF..." and
// "Close". The Review workspace opens it with the report of the session and
// range it shows (io::build_clinician_report() runs before, it reads the
// session); saving goes through write_report_pdf() and so through the rules
// of io/output_file.h: never over the session, an existing file only after
// the file dialog's own "replace?" question.
//
// Lifecycle: construct with the report (pages rendered once) -> exec() or
// show() -> savePdf() any number of times. GUI thread only.
#include <string>
#include <vector>

#include <QDialog>
#include <QString>

#include "io/export/clinician_report.h"

class QLabel;
class QPushButton;
class QVBoxLayout;

namespace metrack::ui {

class ReportPreviewDialog : public QDialog {
  Q_OBJECT
 public:
  // `inputs`: files the PDF must never replace besides the report's session.
  explicit ReportPreviewDialog(io::ClinicianReport report, QWidget* parent = nullptr,
                               std::vector<std::string> inputs = {});

  // Writes the PDF; false (and lastMessage() says why) when it is refused or
  // fails. For the button and for tests.
  bool savePdf(const QString& path, bool force);
  // What the last save did: "Saved ... (2 pages)" or the error.
  QString lastMessage() const { return last_message_; }
  int pageCount() const;
  const io::ClinicianReport& report() const { return report_; }

 private slots:
  void onSaveClicked();

 private:
  void showPages();

  io::ClinicianReport report_;
  std::vector<std::string> inputs_;
  QVBoxLayout* pages_layout_ = nullptr;
  QLabel* status_ = nullptr;
  QPushButton* save_ = nullptr;
  QString last_message_;
};

}  // namespace metrack::ui
