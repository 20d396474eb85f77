#pragma once
// The Live workspace's Lab Streaming Layer toggle (docs/user/lsl.md#the-studio): a
// checkable "Stream to LSL" action, off at every start of the studio; a settings dialog
// for the stream name prefix, the discovery scope and the serving address (remembered
// in QSettings); a status bar label that says what is streamed and to how many
// consumers. While on and a source runs, the run's results, events and coil alarms go
// out through io::LiveLslStreams (io/jobs/lsl_live.h), the code `record --lsl` uses:
// the GUI thread hands samples to the network thread through lock-free queues and
// never waits for a consumer; the engine never sees one.
#include <memory>
#include <optional>
#include <string>

#include <QAction>
#include <QLabel>
#include <QObject>
#include <QWidget>

#include "core/rig.h"
#include "io/jobs/lsl_live.h"

namespace metrack::ui {

class LslControl : public QObject {
  Q_OBJECT
 public:
  explicit LslControl(QWidget* parent);
  ~LslControl() override;

  QAction* toggleAction() const { return toggle_; }
  QAction* settingsAction() const { return settings_; }
  QLabel* statusLabel() const { return label_; }

  // The prefix, scope and address (read from QSettings at construction).
  const io::LslLiveOptions& options() const { return options_; }
  // Saves them; when streaming, the streams are served again with them.
  void setOptions(const io::LslLiveOptions& options);
  // Turns streaming on or off (the action's state).
  void setEnabled(bool on);
  bool enabled() const { return toggle_->isChecked(); }
  // Streams are being served (on, and a source runs).
  bool streaming() const { return streams_ != nullptr; }
  const io::LiveLslStreams* streams() const { return streams_.get(); }

  // The workspace's run: a source started with this rig (streams served if on) ...
  void runStarted(const Rig& rig, const std::string& estimator, const std::string& calibration_json);
  // ... its engine restarted at sample 0 (a recording starts or ends) ...
  void engineRestarted();
  // ... and ended (the streams go).
  void runStopped();
  void pushResult(const FrameResult& result);
  void pushEvent(double time_s, const std::string& label);
  void markStart(const std::string& label);
  void markStop(const std::string& label, std::int64_t frames);  // LiveLslStreams::mark_stop
  // Updates the status label (consumer count); the workspace calls it with its status.
  void refresh();
  QString statusText() const { return label_->isVisible() ? label_->text() : QString(); }

 signals:
  void message(const QString& line);  // for the workspace's log
  void failed(const QString& why);     // the streams could not be served (toggle back off)

 private:
  void serve();
  void showSettings();
  struct Run {
    Rig rig;
    std::string estimator, calibration_json;
  };
  QWidget* parent_;
  QAction* toggle_;
  QAction* settings_;
  QLabel* label_;
  io::LslLiveOptions options_;
  std::optional<Run> run_;
  std::unique_ptr<io::LiveLslStreams> streams_;
};

}  // namespace metrack::ui
