#pragma once
// The Calibrate workspace: the spatial calibration wizard (paper 2.3, Table 1;
// docs/user/calibrate.md). A QWizard of six pages over the same io functions as `metrack
// calibrate`, so the GUI and the CLI give the same weights for the same inputs:
//
//   1 Rig and reference  the simulated rig (its truth is the reference) or a
//                        rig file with optical reference files
//   2 Collect            recordings made now from the live source into HDF5
//                        sessions (io::Acquisition, as Live records), or
//                        added from sessions or audio + reference files; each
//                        is loaded by io::load_recording on the job runner;
//                        per pair the coverage (core/calibration/coverage.h),
//                        live for the pair being recorded
//   3 Align              each imported reference's time offset
//                        (io::align_recording), accepted or overridden
//   4 Train              io::calibrate_recordings on the job runner, per-pair
//                        progress and cost curves, Cancel keeps the best weights
//   5 Results            the before/after table of training and validation,
//                        error-vs-distance scatter, overfitting warnings
//   6 Save and apply     the calibration JSON and the calibration set
//                        (io/session_h5/calibration_set.h) through
//                        io/output_file.h; Apply puts it on the running source
//
// Threads: the GUI thread polls the acquisition and the job runner on a 100 ms
// timer; jobs (loading, aligning, training) run on the runner's thread and
// touch only what they captured (shared_ptr results, a mutex-guarded cost log).
//
// Lifecycle: construct -> the pages in order -> Finish (the wizard restarts
// with the recordings kept) -> close (stops a recording, cancels a job).
//
// One file per page: calibrate_rig_page.cpp, calibrate_collect_page.cpp,
// calibrate_align_page.cpp, calibrate_train_page.cpp,
// calibrate_results_page.cpp, calibrate_save_page.cpp; the wizard, the shared
// state and the job outcomes in calibrate_workspace.cpp.
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include <QLabel>
#include <QMainWindow>
#include <QTimer>

#include "core/calibration/coverage.h"
#include "core/rig.h"
#include "io/acquisition/acquisition.h"
#include "io/jobs/calibrate.h"
#include "io/jobs/job_runner.h"
#include "ui/shell/workspace.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QRadioButton;
class QSpinBox;
class QTableWidget;
class QWizard;
class QWizardPage;

namespace metrack::ui {

class PlotWidget;
class GatedPage;

class CalibrateWorkspace : public QMainWindow, public Workspace {
  Q_OBJECT
 public:
  enum Page { kRigPage, kCollectPage, kAlignPage, kTrainPage, kResultsPage, kSavePage };

  // One recording of the calibration.
  struct Entry {
    QString spec;    // what io::load_recording reads ("s.h5", "s.h5:ref.tsv", "a.wav:ref.tsv")
    QString title;   // shown
    QString motion;  // "gait", "wand A0-S1", "file"
    bool validation = false;
    enum class State { kRecording, kNeedsReference, kQueued, kLoading, kLoaded, kFailed };
    State state = State::kQueued;
    QString message;  // why it failed
    std::shared_ptr<io::RecordingFields> fields;
    // Align page: an imported reference needs an accepted offset.
    bool offset_accepted = false;
    QString alignment_message;
  };

  explicit CalibrateWorkspace(QWidget* parent = nullptr);
  ~CalibrateWorkspace() override;

  QString workspaceTitle() const override { return "Calibrate"; }
  bool acquiring() const override { return acquisition_.running(); }
  bool recordingData() const override { return acquisition_.recording(); }
  void stopAcquisition() override;
  QList<QMenu*> workspaceMenus() const override { return menus_; }

  // Page 1, as the user would set it. Simulated: `imperfections` default |
  // noise-only | none, `fast` = faster than real time. Returns false (message
  // on the page) when the rig cannot be used.
  bool useSimulatedRig(const QString& imperfections = "default", int rig_seed = 1,
                       bool fast = false);
  bool useRigFile(const QString& path, const QString& audio_device = {});
  void setRecordFolder(const QString& folder);
  QString recordFolder() const { return folder_; }

  // Page 2. Records `seconds` from the live source into a new session of the
  // record folder ("gait" or a wand recording of `pair`); loaded when done.
  bool recordNow(const QString& motion, bool validation, double seconds, const QString& pair = {});
  void stopRecording();
  // A recording on disk: a session, or audio + reference ("a.wav:ref.tsv").
  void addRecording(const QString& spec, bool validation);
  // Attaches an optical reference file to a session recorded without one.
  bool importReference(int entry, const QString& reference_path);
  void removeRecording(int entry);
  void setValidation(int entry, bool validation);

  // Page 3.
  void estimateOffsets();
  bool setOffset(int entry, double offset_s);

  // Page 4. method "paper-gd" | "lm"; estimator "paper" | "precise" (the
  // recordings' ratios smoothed first, io::apply_estimator, on copies: the
  // loaded recordings stay the paper estimator's for another training).
  bool startTraining(const QString& method, int threads = 2, double max_distance_m = 0.6,
                     const QString& estimator = "paper");
  void cancelTraining();

  // Page 6. Empty set_path: no set. False + message on error (files exist, ...).
  bool save(const QString& calibration_path, const QString& set_path, const QString& operator_name,
            bool replace = false);
  // The saved calibration on the running source (reopened with it), and told
  // to the shell (calibrationApplied) for the Live workspace.
  bool applyCalibration();
  // What the Save page lists: method, the before/after means, the recordings.
  QString saveSummary() const;

  // For tests and tools.
  QWizard* wizard() const { return wizard_; }
  const std::vector<Entry>& entries() const { return entries_; }
  const std::optional<io::CalibrateReport>& report() const { return report_; }
  const std::optional<Rig>& rig() const { return rig_; }
  std::vector<calibration::PairCoverage> coverage() const;  // training, per rig pair
  QString lastMessage() const { return message_; }
  bool busy() const;  // recording, or a job running or queued
  QString savedCalibration() const { return saved_calibration_; }
  QTableWidget* resultsTable() const { return results_table_; }
  void tick();
  void setQuestionHandler(std::function<bool(const QString&, const QString&)> f) {
    ask_ = std::move(f);
  }

 signals:
  void calibrationApplied(const QString& path);

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  QWizardPage* buildRigPage();
  QWizardPage* buildCollectPage();
  QWizardPage* buildAlignPage();
  QWizardPage* buildTrainPage();
  QWizardPage* buildResultsPage();
  QWizardPage* buildSavePage();
  bool rigPageComplete() const;
  bool collectPageComplete() const;
  bool alignPageComplete() const;
  bool applyRigPage();

  void startNextLoad();
  void onJobDone(const io::JobOutcome& outcome);
  void onAcquisitionEvent(const io::AcquisitionEvent& event);
  void refreshCollect();
  void refreshLiveCoverage();
  void refreshAlign();
  void refreshAlignPlot();
  void refreshTrain();
  void refreshResults();
  void refreshScatter();
  void refreshAll();
  std::vector<const io::RecordingFields*> loaded(bool validation) const;
  QString newSessionPath(const QString& stem) const;
  void message(const QString& text, bool error = false);
  bool ask(const QString& title, const QString& text);

  // State.
  std::optional<Rig> rig_;
  io::SourceOptions source_options_;
  bool simulated_ = true;
  bool has_live_source_ = true;
  int recordings_made_ = 0;
  QString folder_;
  std::vector<Entry> entries_;
  std::deque<int> load_queue_;
  int recording_entry_ = -1;
  std::optional<calibration::PairCoverage> live_coverage_;
  QString live_pair_;
  std::optional<io::CalibrateReport> report_;
  io::TrainOptions train_options_;
  QString saved_calibration_;
  QString message_;

  io::Acquisition acquisition_;
  io::JobRunner jobs_;
  // What the running job returns (read after its outcome).
  enum class JobKind { kNone, kLoad, kAlign, kTrain } job_kind_ = JobKind::kNone;
  std::vector<int> job_entries_;  // the entries a load job loads
  std::shared_ptr<std::vector<io::LoadedRecording>> job_loaded_;
  std::shared_ptr<std::vector<std::pair<int, std::string>>> job_align_errors_;
  std::shared_ptr<std::optional<io::CalibrateReport>> job_report_;
  // The recordings a training ran on (the loaded ones, or their smoothed
  // copies for the precise estimator): the results, scatter and set use them.
  struct TrainedFields {
    std::vector<std::shared_ptr<const io::RecordingFields>> train, validate;
  };
  std::shared_ptr<TrainedFields> job_fields_;
  TrainedFields trained_;
  std::vector<const io::RecordingFields*> trained(bool validation) const;
  struct CostLog {
    std::mutex mutex;
    std::map<std::string, std::vector<double>> cost_m2;  // per pair, per iteration
    std::map<std::string, bool> done;
  };
  std::shared_ptr<CostLog> cost_log_;

  // Widgets.
  QWizard* wizard_ = nullptr;
  std::vector<GatedPage*> pages_;
  QList<QMenu*> menus_;
  QTimer timer_;
  std::function<bool(const QString&, const QString&)> ask_;
  // Page 1.
  QRadioButton* sim_radio_ = nullptr;
  QRadioButton* file_radio_ = nullptr;
  QComboBox* imperfections_ = nullptr;
  QSpinBox* rig_seed_ = nullptr;
  QCheckBox* fast_ = nullptr;
  QLineEdit* rig_path_ = nullptr;
  QLineEdit* device_ = nullptr;
  QLineEdit* folder_edit_ = nullptr;
  QLabel* rig_message_ = nullptr;
  // Page 2.
  QComboBox* motion_ = nullptr;
  QComboBox* wand_pair_ = nullptr;
  QComboBox* role_ = nullptr;
  QDoubleSpinBox* duration_ = nullptr;
  QPushButton* record_button_ = nullptr;
  QTableWidget* entry_table_ = nullptr;
  QTableWidget* coverage_table_ = nullptr;
  PlotWidget* histogram_ = nullptr;
  int histogram_curve_ = -1, live_histogram_curve_ = -1;
  QLabel* live_label_ = nullptr;
  QLabel* collect_message_ = nullptr;
  QProgressBar* load_progress_ = nullptr;
  // Page 3.
  QTableWidget* align_table_ = nullptr;
  PlotWidget* align_plot_ = nullptr;
  int align_me_ = -1, align_ref_ = -1;
  QDoubleSpinBox* offset_ms_ = nullptr;
  QLabel* align_message_ = nullptr;
  // Page 4.
  QComboBox* method_ = nullptr;
  QComboBox* estimator_ = nullptr;
  std::string saved_estimator_ = "paper";  // of the saved calibration
  QSpinBox* threads_ = nullptr;
  QDoubleSpinBox* max_distance_ = nullptr;
  QPushButton* train_button_ = nullptr;
  QPushButton* cancel_button_ = nullptr;
  QProgressBar* train_progress_ = nullptr;
  QTableWidget* train_table_ = nullptr;
  PlotWidget* cost_plot_ = nullptr;
  std::map<std::string, int> cost_curves_;
  QLabel* train_message_ = nullptr;
  // Page 5.
  QTableWidget* results_table_ = nullptr;
  QComboBox* scatter_pair_ = nullptr;
  PlotWidget* scatter_ = nullptr;
  int scatter_before_ = -1, scatter_after_ = -1;
  QLabel* results_message_ = nullptr;
  // Page 6.
  QLineEdit* calibration_path_ = nullptr;
  QLineEdit* set_path_ = nullptr;
  QLineEdit* operator_ = nullptr;
  QCheckBox* replace_ = nullptr;
  QLabel* save_message_ = nullptr;
  QPushButton* apply_button_ = nullptr;
};

}  // namespace metrack::ui
