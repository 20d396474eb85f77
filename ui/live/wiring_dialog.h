#pragma once
// The wiring check's dialog (the Live workspace's source panel, "Check wiring…"): runs
// io::check_wiring - the job `metrack check-wiring` runs - on a JobRunner off the GUI thread,
// with progress and Cancel, then shows its report: one row per coil's output (where it was
// heard, at what level, and whether that is what the rig says), the inputs that disagree or
// hear something unexpected, the swaps, and the same lines the CLI prints. Save writes the
// JSON report (`metrack check-wiring --out`); never over an existing file.
//
// Lifecycle: construct with the source's options (starts the check at once) -> the job's
// progress -> finished(agrees) once the report is shown (or the error / cancel) -> close.
#include <optional>

#include <QDialog>
#include <QLabel>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <QTimer>

#include "io/jobs/check_wiring.h"
#include "io/jobs/job_runner.h"

namespace metrack::ui {

class WiringDialog : public QDialog {
  Q_OBJECT
 public:
  WiringDialog(const io::CheckWiringOptions& options, QWidget* parent = nullptr);
  ~WiringDialog() override;

  bool done() const { return done_; }
  // The finished check's result (empty while it runs, after an error or a cancel).
  const std::optional<io::CheckWiringResult>& result() const { return result_; }
  QString summary() const { return summary_->text(); }
  QString reportText() const { return lines_->toPlainText(); }
  // Writes the JSON report to `path` (refuses an existing file); false with the reason shown.
  bool saveReport(const QString& path);

 signals:
  void finished(bool agrees);

 private:
  void poll();
  void show_result();

  io::JobRunner runner_;
  std::optional<io::CheckWiringResult> result_;
  std::shared_ptr<std::optional<io::CheckWiringResult>> slot_;
  QLabel* summary_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QTableWidget* table_ = nullptr;
  QPlainTextEdit* lines_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QPushButton* save_ = nullptr;
  QTimer timer_;
  bool done_ = false;
};

}  // namespace metrack::ui
