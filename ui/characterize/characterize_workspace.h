#pragma once
// The Characterize workspace: the sensor characterization workbench (paper
// 2.2; docs/user/characterize.md). A newly fabricated element sits in a Helmholtz coil beside a
// reference magnetometer; band-limited noise drives the coil.
//
//   setup panel -> io::Bench (its device and worker threads; every sample
//   averaged, and recorded into a characterization session)
//   GUI thread, QTimer every 100 ms: Bench::poll() (a failed device, a replay
//   that ended, clip protection) and, when the bench published a new snapshot
//   (~3 Hz), the live views: ASDs of both channels, |H1| and its phase, the
//   coherence, and the averaging progress (the random error of |H1| over the
//   fit band, ready below 5 %).
//   Stop & fit: the noise stops, the final averages are fitted by
//   characterization::characterize on the shared io::JobRunner (off the GUI
//   thread, cancellable), the session gets the fit and closes; the result
//   goes into the queue table and the Figure-3 overlay.
//   Write into rig: the fitted elements into a rig file through
//   io::write_elements_into_rig (a new file, or the rig replaced keeping a
//   backup), the same path `metrack characterize --update` takes.
// The GUI does no DSP: curves come from core/characterization/workbench_view.h.
//
// Lifecycle: construct (restores its layout) -> start() -> stopAndFit() ->
// (the job's outcome on a later tick) -> start() for the next element ...
// -> close (stops, closes a session without a fit, saves the layout).
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include <QLabel>
#include <QMainWindow>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <QTimer>

#include "core/rig.h"
#include "io/acquisition/bench.h"
#include "io/jobs/characterize_job.h"
#include "io/jobs/job_runner.h"
#include "ui/shell/workspace.h"

namespace metrack::ui {

class BenchSetupPanel;
class PlotWidget;

class CharacterizeWorkspace : public QMainWindow, public Workspace {
  Q_OBJECT
 public:
  // One row of the queue: an element to characterize, and what came of it.
  struct QueueItem {
    QString element;
    enum class State { kPending, kMeasuring, kFitting, kFitted, kFailed } state = State::kPending;
    std::optional<io::CharacterizeReport> report;
    QString session_path;
    QString message;  // why it failed, or what the gates say
    bool written = false;
  };

  explicit CharacterizeWorkspace(QWidget* parent = nullptr);
  ~CharacterizeWorkspace() override;

  QString workspaceTitle() const override { return "Characterize"; }
  bool acquiring() const override { return bench_.running(); }
  bool recordingData() const override { return bench_.running() && record_sessions_; }
  void stopAcquisition() override;
  QList<QMenu*> workspaceMenus() const override { return menus_; }

  // Noise on for the element in the setup panel; false (message shown) if the
  // source cannot be opened or the setup is impossible.
  bool start();
  // Noise off; the averages are fitted on the job runner.
  bool stopAndFit();
  void resetAverages();
  // Adds elements to the queue (pending); the first pending one goes into the
  // setup panel when nothing is being measured.
  void queueElements(const QStringList& elements);
  // The fitted elements that pass the gates (or all fitted, with force) into
  // the rig: out_path "" = in place (a backup is kept). False + message on error.
  bool writeIntoRig(const QString& out_path, bool include_failed_gates = false);
  bool openRig(const QString& path);
  // An earlier characterization session of an element: its fit becomes the
  // "previous" curve and the reference of the changes for that element
  // (instead of the rig's values).
  bool compareWithSession(const QString& path);
  void setRecordFolder(const QString& folder) { record_folder_ = folder; }
  void setRecordSessions(bool on) { record_sessions_ = on; }

  // For tests and tools.
  BenchSetupPanel* setupPanel() const { return setup_; }
  const io::Bench& bench() const { return bench_; }
  const std::vector<QueueItem>& queue() const { return queue_; }
  QTableWidget* queueTable() const { return table_; }
  bool fitting() const { return jobs_.busy(); }
  QString lastMessage() const { return message_; }
  QString logText() const { return log_->toPlainText(); }
  const std::optional<io::CharacterizeReport>& lastFit() const { return last_fit_; }
  const std::optional<io::BenchStatus>& lastStatus() const { return status_; }
  PlotWidget* transferPlot() const { return magnitude_plot_; }
  PlotWidget* fitPlot() const { return fit_plot_; }
  QDockWidget* dock(const QString& object_name) const;
  void tick();
  // Replaces yes/no questions (tests).
  void setQuestionHandler(std::function<bool(const QString&, const QString&)> f) {
    ask_ = std::move(f);
  }

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  QDockWidget* addDock(const QString& title, const QString& name, QWidget* w,
                       Qt::DockWidgetArea area);
  void redrawLive(const io::BenchStatus& status);
  void showFit(const io::CharacterizeReport& report);
  void onFitDone(const io::JobOutcome& outcome);
  void refreshTable();
  void updateActions();
  void restartForNewSetup();
  bool awaitingFit() const;
  QueueItem& currentItem();
  std::optional<Element> previousElement(const QString& name) const;
  void message(const QString& text, bool error = false);
  void log(const QString& line);
  bool ask(const QString& title, const QString& text);

  io::Bench bench_;
  io::JobRunner jobs_;
  std::shared_ptr<std::optional<io::CharacterizeReport>> job_result_;
  std::optional<io::BenchStatus> status_;
  std::uint64_t drawn_generation_ = 0;
  std::optional<io::CharacterizeReport> last_fit_;
  std::vector<QueueItem> queue_;
  int current_ = -1;  // the queue row being measured or fitted
  std::optional<Rig> rig_;
  std::map<QString, Element> earlier_;  // element -> an earlier session's fit
  QString rig_path_;
  QString record_folder_;
  bool record_sessions_ = true;

  BenchSetupPanel* setup_ = nullptr;
  PlotWidget* asd_plot_ = nullptr;
  PlotWidget* magnitude_plot_ = nullptr;
  PlotWidget* phase_plot_ = nullptr;
  PlotWidget* coherence_plot_ = nullptr;
  PlotWidget* fit_plot_ = nullptr;
  PlotWidget* residual_plot_ = nullptr;
  int asd_me_ = -1, asd_ref_ = -1, mag_ = -1, mag_prev_ = -1, phase_ = -1, coh_ = -1;
  int fit_measured_ = -1, fit_bandpass_ = -1, fit_sweep_ = -1, fit_refined_ = -1, fit_prev_ = -1,
      residual_ = -1;
  QTableWidget* table_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QProgressBar* readiness_ = nullptr;
  QLabel* averages_label_ = nullptr;
  QLabel* state_label_ = nullptr;
  QLabel* message_label_ = nullptr;
  QAction* start_action_ = nullptr;
  QAction* fit_action_ = nullptr;
  QAction* reset_action_ = nullptr;
  QAction* write_action_ = nullptr;
  QList<QMenu*> menus_;
  QTimer timer_;
  QString message_;
  std::function<bool(const QString&, const QString&)> ask_;
};

}  // namespace metrack::ui
