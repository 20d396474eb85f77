#pragma once
// metrack-studio's Live workspace: operate an experiment live (docs/user/live.md).
//
//   source (SourcePanel -> io::open_source) -> io::Engine (its own threads)
//   GUI thread, QTimer every 33 ms: poll_results() -> distance grid, coil
//   monitor, channel health; poll_raw() -> spectrum monitors; redraw what is
//   visible (distances 30 Hz, coils and pose 10 Hz, spectra 3 Hz, health 1 Hz).
//   Nothing on the GUI thread can stall acquisition: the engine's rings drop
//   results for the GUI (counted) rather than wait for it.
//
// Recording: Record = stop the engine and start it again with an
// io::SessionRecordTarget (the session starts at sample 0 with fresh pipeline
// state, so a replay of the file reproduces its distances); Stop recording =
// stop (the writer closes the file before stop() returns) and start again
// without a target. Closing the window while recording asks first and then
// stops the engine, which closes the session.
//
// Lifecycle: construct (views for the simulated rig, restores the saved dock
// layout) -> start() [opens the chosen source] -> startRecording() /
// stopRecording() -> stop() -> ... -> close (saves the layout).
#include <chrono>
#include <functional>
#include <optional>
#include <memory>
#include <vector>

#include <QDockWidget>
#include <QLabel>
#include <QLineEdit>
#include <QMainWindow>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QTimer>

#include "core/live/channel_health.h"
#include "core/live/coil_monitor.h"
#include "core/live/spectrum_monitor.h"
#include "io/acquisition/acquisition.h"
#include "io/engine/engine.h"
#include "io/record/session_record.h"
#include "ui/live/coil_panel.h"
#include "ui/live/distance_grid.h"
#include "ui/live/health_panel.h"
#include "ui/live/lsl_control.h"
#include "ui/live/pose_panel.h"
#include "ui/live/spectrum_view.h"
#include "ui/live/rig_view.h"
#include "ui/shell/workspace.h"
#include "ui/live/source_panel.h"
#include "ui/live/lsl_reference_panel.h"
#include "io/jobs/lsl_reference.h"

namespace metrack::ui {

class LiveWorkspace : public QMainWindow, public Workspace {
  Q_OBJECT
 public:
  using ResultObserver =
      std::function<void(const FrameResult&, const std::vector<double>& reference_m)>;

  explicit LiveWorkspace(QWidget* parent = nullptr);
  ~LiveWorkspace() override;

  // Opens the source chosen in the source panel and starts the engine.
  // False (with the error in a dialog and the log) if that fails.
  bool start();
  void stop();
  bool running() const;
  // Replays a session at 1x from `from_s` (its own rig and calibration:
  // what was recorded, from that moment; the Review workspace's "Play from
  // here"). Live's own configuration (the source panel, its calibration and
  // estimator) is not changed: the replay is this one run, and the next Start
  // runs Live's own source again. False (error shown) if it cannot be opened.
  bool playSession(const QString& path, double from_s);
  bool playingSession() const { return playing_session_; }
  // Takes `path` as Live's calibration (with its own estimator) and runs with
  // it. When it cannot be opened, or it was trained on another rig and the
  // question is answered No, Live is left as it was: the calibration and
  // estimator before, running again if it ran. Returns whether it was applied.
  bool applyCalibration(const QString& path);
  // Restarts the engine with a session target (starting the source first if
  // needed). False (error shown) if the file exists or cannot be created.
  // all_channels: store every device channel, not only the rig's (RecordingRequest).
  bool startRecording(const QString& path, const io::SessionMetadata& metadata, bool raw = true,
                      bool all_channels = false);
  void stopRecording();
  bool recording() const { return acquisition_.recording(); }
  // The Stop button: the engine stops (carriers fade out, a session is
  // closed and fsynced) off the GUI thread; the timer notices when it is done.
  void requestStop();
  bool stopping() const { return acquisition_.stopping(); }
  // Marks an event in the recording and on the distance plots.
  void markEvent(const QString& label);
  // Splits the live views so that all of them are visible at once.
  void tileViews();

  // Workspace (ui/shell/workspace.h): the shell's Live workspace.
  QString workspaceTitle() const override { return "Live"; }
  bool acquiring() const override { return running(); }
  bool recordingData() const override { return recording(); }
  void stopAcquisition() override { stop(); }
  QList<QMenu*> workspaceMenus() const override { return menus_; }

  // For tests and tools.
  DistanceGrid* distanceGrid() const { return grid_; }
  LslReferencePanel* lslReferencePanel() const { return lsl_reference_panel_; }
  // The reference from motion capture Live shows (null: the source's own).
  const io::LiveReferenceFeed* lslReference() const { return lsl_reference_.get(); }
  CoilPanel* coilPanel() const { return coil_panel_; }
  SpectrumView* spectrumView() const { return spectrum_view_; }
  HealthPanel* healthPanel() const { return health_panel_; }
  PosePanel* posePanel() const { return pose_panel_; }
  SourcePanel* sourcePanel() const { return source_panel_; }
  RigView* rigView() const { return rig_view_; }
  LslControl* lslControl() const { return lsl_; }
  QDockWidget* dock(const QString& object_name) const;
  io::Engine* engine() { return acquisition_.engine(); }
  io::Device* device() { return acquisition_.source().device.get(); }
  const io::Acquisition& acquisition() const { return acquisition_; }
  const live::SpectrumMonitor* spectrumMonitor() const { return spectrum_.get(); }
  const live::CoilMonitor* coilMonitor() const { return coil_monitor_.get(); }
  // The newest result the GUI took from the engine (what the tiles show).
  const FrameResult& lastResult() const { return last_; }
  // Called for every result the GUI takes, after the views got it.
  void setResultObserver(ResultObserver f) { observer_ = std::move(f); }
  QString lastError() const { return last_error_; }
  QString logText() const { return log_->toPlainText(); }
  QString statusText() const;
  // Replaces the "stop the recording and close?" question (tests).
  void setCloseConfirmation(std::function<bool()> f) { confirm_close_ = std::move(f); }
  // Replaces yes/no questions such as "apply another rig's calibration?"
  // (tests); gets the title and the text, returns the answer.
  void setQuestionHandler(std::function<bool(const QString&, const QString&)> f) {
    ask_ = std::move(f);
  }
  // Runs one timer tick now (tests; the timer does it live).
  void tick();
  void openRigFile(const QString& path);
  // File > Save rig as…: the rig of the running source, or of the source the
  // panel would open. Over an existing file only with `replace` (the file
  // dialog asked), never over the rig the source reads (error shown).
  bool saveRigAs(const QString& path, bool replace = false);

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  // Logs and marks the replayed session's events up to this time.
  void markReplayedEvents(double up_to_s);
  void buildViews(const Rig& rig, int input_channels);
  bool startEngine();
  void resetRate();
  void logRecording(const io::RecordingSummary& summary);
  void onAcquisitionEvent(const io::AcquisitionEvent& event);
  void updateStatus();
  void updateDeviceLabel();
  void updateActions();
  void clearViews();
  void reportError(const QString& title, const QString& message);
  void log(const QString& line);
  void showRecordDialog();
  QDockWidget* addDock(const QString& title, const QString& name, QWidget* w,
                       Qt::DockWidgetArea area);
  void replaceDockWidget(QDockWidget* dock, QWidget* w);

  // Raw frames the engine keeps for the GUI: 32 frames = 0.34 s, enough for a
  // tick or two of GUI stall; beyond that the spectra skip frames, nothing else.
  static constexpr int kRawTapFrames = 32;
  // The source, engine and recording: the acquisition path `metrack record`
  // uses too.
  io::Acquisition acquisition_{io::Acquisition::Options{kRawTapFrames}};
  std::size_t next_replay_event_ = 0;  // the replayed session's next event to mark

  std::unique_ptr<live::SpectrumMonitor> spectrum_, health_spectrum_;
  std::unique_ptr<live::CoilMonitor> coil_monitor_;
  std::unique_ptr<live::ChannelHealth> health_;
  std::vector<live::CoilState> logged_coil_state_;

  DistanceGrid* grid_ = nullptr;
  LslReferencePanel* lsl_reference_panel_ = nullptr;
  std::unique_ptr<io::LiveReferenceFeed> lsl_reference_;
  // Connects the panel's stream (start()); on failure Live goes on with the source's own.
  void startLslReference();
  void pollLslReference();
  CoilPanel* coil_panel_ = nullptr;
  SpectrumView* spectrum_view_ = nullptr;
  HealthPanel* health_panel_ = nullptr;
  PosePanel* pose_panel_ = nullptr;
  SourcePanel* source_panel_ = nullptr;
  RigView* rig_view_ = nullptr;
  LslControl* lsl_ = nullptr;  // the LSL toggle and, while on, the run's streams
  QPlainTextEdit* log_ = nullptr;
  QDockWidget *distance_dock_ = nullptr, *spectrum_dock_ = nullptr, *coil_dock_ = nullptr,
              *health_dock_ = nullptr, *rig_dock_ = nullptr, *source_dock_ = nullptr,
              *log_dock_ = nullptr, *pose_dock_ = nullptr;

  QList<QMenu*> menus_;
  QAction* start_action_ = nullptr;
  QAction* record_action_ = nullptr;
  QLineEdit* event_label_ = nullptr;
  QPushButton* event_button_ = nullptr;
  QLabel* state_label_ = nullptr;
  QLabel* rate_label_ = nullptr;
  QLabel* drop_label_ = nullptr;
  QLabel* device_label_ = nullptr;  // the device's latency and lost blocks
  QLabel* record_label_ = nullptr;
  QLabel* disk_label_ = nullptr;
  QLabel* alarm_label_ = nullptr;
  QMessageBox* error_box_ = nullptr;

  QTimer timer_;
  long long ticks_ = 0;
  FrameResult last_;
  ResultObserver observer_;
  QString last_error_;
  QString record_folder_;
  // playSession(): the options of the one run start() is asked for next, and
  // whether the running source is such a replay.
  std::optional<io::SourceOptions> pending_play_;
  bool playing_session_ = false;
  std::function<bool()> confirm_close_;
  std::function<bool(const QString&, const QString&)> ask_;
  bool ask(const QString& title, const QString& text);
  std::chrono::steady_clock::time_point rate_since_{};
  std::int64_t rate_frames_ = 0;
  double frame_rate_hz_ = 0.0;
};

}  // namespace metrack::ui
