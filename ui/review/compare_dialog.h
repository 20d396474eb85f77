#pragma once
// Review's "Compare visits…" (docs/user/compare.md): two or more sessions of
// one subject chosen, then the table `metrack compare` prints
// (io::CompareResult::table, the same strings) and the knee pairs' curves
// overlaid per visit (left red, right blue; visit 1 dashed, the last solid),
// with the normative band chosen from the built-in ones. "Save PDF…" writes
// what `metrack compare --report` writes.
//
// The comparison runs on the GUI thread: it reads each session's per-frame
// results once (a ten-minute walk is a few MB), a fraction of a second each.
#include <optional>

#include <QDialog>
#include <QStringList>

#include "io/jobs/compare.h"

class QComboBox;
class QCustomPlot;
class QLabel;
class QListWidget;
class QPushButton;
class QTableWidget;

namespace metrack::ui {

class CompareDialog : public QDialog {
  Q_OBJECT

 public:
  // `sessions`: the sessions listed at first (e.g. the one open in Review).
  explicit CompareDialog(const QStringList& sessions = {}, QWidget* parent = nullptr);
  ~CompareDialog() override;

  // The listed sessions, in visit order (the first is the baseline).
  QStringList sessions() const;
  void setSessions(const QStringList& paths);
  void setBand(const QString& name);
  QString band() const;

  // Runs the comparison of the listed sessions; false with the message
  // shown (status label) when it is refused.
  bool compare();
  const std::optional<io::CompareResult>& result() const { return result_; }
  QString status() const;

  // The table and the plot (for tests and screenshots).
  QTableWidget* table() const { return table_; }
  QCustomPlot* plot() const { return plot_; }

  // Writes the PDF (comparison page + the last visit's clinician report);
  // false with the message shown when refused.
  bool savePdf(const QString& path, bool force = false);

 private:
  void addSessions();
  void removeSelected();
  void moveSelected(int delta);
  void showResult();

  QListWidget* list_ = nullptr;
  QComboBox* band_ = nullptr;
  QPushButton* compare_button_ = nullptr;
  QPushButton* pdf_button_ = nullptr;
  QLabel* status_ = nullptr;
  QTableWidget* table_ = nullptr;
  QCustomPlot* plot_ = nullptr;
  std::optional<io::CompareResult> result_;
};

}  // namespace metrack::ui
