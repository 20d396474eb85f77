#pragma once
// The Review workspace: a recorded session, read back (docs/user/review-and-export.md). Never
// acquires. Over io::SessionOverview (metadata, events, min/max envelopes of
// every pair, without raw samples) and the reader's windows of frames:
//
//   - File ▸ Open session…, the recent sessions (QSettings "review/recent"),
//     or a .h5 dropped onto the window
//   - a metadata panel (subject, task, operator, notes, start, duration,
//     frames, pairs, calibration, end reason) and the events (click: the
//     10 s around the event become the range)
//   - an overview strip of the whole session for one pair: the min and max
//     envelope, the selected range between two markers; "from"/"to" spin
//     boxes select the range (default: the first 10 s)
//   - the distance grid of the range: one plot per pair, distance and
//     reference (dashed)
//   - statistics of the range per pair: frames, valid %, n/a by reason, and
//     where the session has a reference MAE, bias, RMSE, max |error|
//     (core/review/range_statistics.h over core/calibration/metrics.h:
//     truth <= 0.6 m, both finite)
//   - the gait parameters of the range (io::run_gait), exports: CSV of the
//     range (io::export_csv), BIDS of the session (io::bids_session_input +
//     io::export_bids, as `metrack export --bids`), the clinician report of
//     the range (io::build_clinician_report, previewed, ui/report)
//   - Play from here: the Live workspace replays the session from the
//     range's start (io::SourceOptions::replay_from_s; sessions with raw
//     samples), so its spectra, coil and health views show that moment
//   - annotations of the range (io/review/annotations.h, a sidecar file: the
//     session is never written), listed with the events
//   - the Stride events tab (stride_event_editor.h): move, delete or add a leg's
//     stride event by hand, undo, save beside the session; Gait uses the edits
//
// Long work (opening, gait, exports, the report's data) runs on a JobRunner
// off the GUI thread, with progress and Cancel in the status bar; one at a
// time. The public bool functions below start that work and wait for it
// (processing events), so scripts and tests get its outcome.
//
// No DSP or statistics here: the frames of a range and their statistics come
// from core (core/review/range_statistics.h), the envelopes from io; this
// class reads the frames, draws them and fills the table.
//
// One file per job: review_workspace.cpp (the window, the session, its
// metadata, events and annotations), review_range.cpp (the overview strip,
// the distance grid and the statistics of the range), review_jobs.cpp (the
// background work: gait parameters, exports, the clinician report),
// stride_event_editor.cpp (the Stride events tab's editing).
//
// Lifecycle: construct -> openSession (any number of times; a failed open
// keeps the previous session) -> setRange ... -> close.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include <QMainWindow>
#include <QStringList>

#include "core/calibration/metrics.h"
#include "core/review/range_statistics.h"
#include "io/export/clinician_report.h"
#include "io/jobs/job_runner.h"
#include "io/review/annotations.h"
#include "ui/shell/workspace.h"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QAction;
class QListWidget;
class QPlainTextEdit;
class QPushButton;
class QTableWidget;
class QTabWidget;
class QFormLayout;
class QGridLayout;
class QProgressBar;
class QTimer;

namespace metrack::io {
class SessionOverview;
}

namespace metrack::ui {

class KneeAnglesTab;
class PlotWidget;
class StrideEventEditor;
class TileGrid;

class ReviewWorkspace : public QMainWindow, public Workspace {
  Q_OBJECT
 public:
  explicit ReviewWorkspace(QWidget* parent = nullptr);
  ~ReviewWorkspace() override;

  QString workspaceTitle() const override { return "Review"; }
  bool acquiring() const override { return false; }
  bool recordingData() const override { return false; }
  void stopAcquisition() override {}
  QList<QMenu*> workspaceMenus() const override { return menus_; }

  // False (and a message naming the file) for a file that is no session, a
  // truncated one, ...; the previous session stays open then.
  bool openSession(const QString& path);
  bool hasSession() const { return overview_ != nullptr; }
  QString sessionPath() const { return path_; }

  // The range the grid, the statistics, the gait and the CSV use (session
  // seconds, clamped to the session).
  void setRange(double from_s, double to_s);
  double rangeFrom() const { return from_s_; }
  double rangeTo() const { return to_s_; }
  // The pair the overview strip shows.
  void setOverviewPair(int pair);

  // The gait parameters of the range into the gait panel; false on an error
  // (shown as text).
  bool computeGait();
  // The static trial (a session of the subject standing still, task
  // "static"; docs/dev/knee-angles.md#static-trial) that the gait results,
  // gait CSV, BIDS export and report of this workspace refer their knee
  // angles to; empty = none. Chosen in the Knee angles tab.
  void setStaticTrial(const QString& path);
  QString staticTrial() const;
  // The knee angles of the range (io::run_gait with the static trial) into
  // the Knee angles tab; false on an error (shown there).
  bool computeKneeAngles();
  KneeAnglesTab* kneeAnglesTab() const { return knee_tab_; }
  // False + message on errors (an existing file without force, ...).
  bool exportCsv(const QString& path, bool force = false);
  // The gait parameters of the range as `metrack export --gait-csv --from
  // --to` writes them (io::gait_parameter_table + io::write_csv_table): the
  // same bytes.
  bool exportGaitCsv(const QString& path, bool force = false);
  // name/authors: dataset_description.json's (empty = io's defaults). A
  // non-empty folder without force is refused here, before any work, with a
  // message that does not talk about options the studio does not show.
  bool exportBids(const QString& dir, bool force = false, const QString& dataset_name = {},
                  const QStringList& authors = {});
  // Review's "Export BIDS…": the dialog (ui/review/bids_export_dialog.h),
  // then for a non-empty folder "Replace the dataset's files in <folder>?".
  void askBidsExport();
  // The clinician report of the range, written without a preview.
  bool exportReport(const QString& path, bool force = false);
  // The report of the range in its preview dialog (Save PDF… there).
  void previewReport();

  // Annotates the range (duration 0 = an instant at onset_s); the text goes
  // to the session's sidecar and into the events list. False + message on
  // an empty text or a sidecar that cannot be written.
  bool addAnnotation(const QString& text, double onset_s, double duration_s);
  const std::vector<io::Annotation>& annotations() const { return annotations_; }
  // An annotation's author: the operator the record dialog remembers, else
  // the name given when Annotate first asked (QSettings "review/author"),
  // else empty.
  QString annotationAuthor() const;
  // Whether Play from here can replay this session (it holds raw samples).
  bool canPlay() const;
  // Emits playRequested(session, range start); false when it cannot play.
  bool playFromRangeStart();
  // A background job is running (or its outcome not taken yet).
  bool busy() const { return jobs_.busy(); }

  // For tests and tools.
  QString lastMessage() const { return message_; }
  QStringList recentFiles() const;
  QTableWidget* statisticsTable() const { return stats_table_; }
  // Per pair over the range (count 0 / NaN without a reference).
  std::vector<calibration::PairErrorStats> rangeStatistics() const;
  std::vector<double> rangeMaxAbsError() const;
  std::vector<std::int64_t> rangeValidFrames() const;
  std::int64_t rangeFrames() const { return range_frames_; }
  PlotWidget* overviewPlot() const { return overview_plot_; }
  int overviewColumns() const { return overview_columns_; }
  int overviewMinCurve() const { return overview_min_; }
  PlotWidget* pairPlot(int pair) const;
  // The reference is added first, so that the estimate is drawn above it.
  int distanceCurve() const { return 1; }
  int referenceCurve() const { return 0; }
  QListWidget* eventsList() const { return events_; }
  QPlainTextEdit* gaitText() const { return gait_text_; }
  StrideEventEditor* strideEditor() const { return stride_editor_; }
  // The Gait tab holds results of another range than the one selected now, or
  // of other stride event edits than the editor's now (its text says so until
  // Gait runs again).
  bool gaitResultsStale() const;
  QLabel* metadataLabel(const QString& field) const;

 signals:
  // The shell switches to Live and replays `path` from `from_s`.
  void playRequested(const QString& path, double from_s);

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildUi();
  void fillMetadata();
  void rebuildGrid();
  void refreshOverview();
  void refreshMarkers();  // the range on the overview
  void refreshRange();
  void addRecent(const QString& path);
  void refreshRecentMenu();
  void message(const QString& text, bool error = false);
  void fillEvents();
  // The clinician report of the open session and the chosen range.
  io::ClinicianReportOptions reportOptions() const;
  // Background work: `work` on jobs_, then `done` on the GUI thread.
  bool startJob(const QString& what, io::JobRunner::Job work,
                std::function<void(const io::JobOutcome&)> done);
  bool waitForJob();  // processes events until the job's outcome is handled
  void pollJob();
  void setSessionButtonsEnabled(bool on);
  void finishOpen(const QString& path, std::unique_ptr<io::SessionOverview> overview,
                  std::vector<io::Annotation> annotations, QString annotation_error);

  std::unique_ptr<io::SessionOverview> overview_;
  QString path_;
  double from_s_ = 0.0, to_s_ = 10.0;
  std::vector<review::PairRangeStatistics> range_stats_;  // per pair, of the range
  std::int64_t range_frames_ = 0;
  int overview_columns_ = 0;
  QString message_;
  bool updating_ = false;
  bool asked_author_ = false;  // Annotate asks for a name once per run, at most

  QList<QMenu*> menus_;
  QMenu* recent_menu_ = nullptr;
  QLabel* status_ = nullptr;
  QFormLayout* meta_form_ = nullptr;
  std::vector<std::pair<QString, QLabel*>> meta_;
  QListWidget* events_ = nullptr;
  QComboBox* pair_combo_ = nullptr;
  PlotWidget* overview_plot_ = nullptr;
  int overview_min_ = -1, overview_max_ = -1;
  QDoubleSpinBox* from_box_ = nullptr;
  QDoubleSpinBox* to_box_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  TileGrid* grid_ = nullptr;
  std::vector<PlotWidget*> pair_plots_;
  std::vector<QLabel*> pair_titles_;
  QTableWidget* stats_table_ = nullptr;
  QPlainTextEdit* gait_text_ = nullptr;
  KneeAnglesTab* knee_tab_ = nullptr;
  QString gait_body_;                                // the last gait report's text
  std::optional<std::pair<double, double>> gait_range_;  // the range it is of, s
  int gait_edits_revision_ = 0;  // the stride editor's revision it used
  StrideEventEditor* stride_editor_ = nullptr;
  void showGaitText();
  QPushButton* gait_button_ = nullptr;
  QPushButton* csv_button_ = nullptr;
  QPushButton* gait_csv_button_ = nullptr;
  QPushButton* bids_button_ = nullptr;
  QPushButton* report_button_ = nullptr;
  QPushButton* play_button_ = nullptr;
  QPushButton* annotate_button_ = nullptr;
  // The File and Review menu items that need an open session (enabled with the buttons).
  QList<QAction*> session_actions_;
  QAction* play_action_ = nullptr;
  QProgressBar* job_progress_ = nullptr;
  QPushButton* cancel_button_ = nullptr;

  std::vector<io::Annotation> annotations_;
  io::JobRunner jobs_;
  QTimer* job_timer_ = nullptr;
  std::function<void(const io::JobOutcome&)> job_done_;
  bool job_ok_ = false;  // the last job's outcome (for the blocking functions)
};

}  // namespace metrack::ui
