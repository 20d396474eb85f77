#include "ui/live/live_workspace.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <utility>

#include <QApplication>
#include <QCloseEvent>
#include <QDateTime>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenuBar>
#include <QScrollBar>
#include <QSettings>
#include <QStandardPaths>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>

#include "core/sim/hardware.h"
#include "io/record/session_replay.h"
#include "io/rig_json.h"
#include "ui/live/byte_text.h"
#include "ui/plots/on_screen.h"
#include "ui/widgets/elided_label.h"
#include "ui/live/record_dialog.h"

namespace metrack::ui {

namespace {
// The GUI polls the engine (docs/dev/architecture.md#threads-and-ownership).
constexpr int kRedrawIntervalMs = 33;  // at most ~30 redraws a second
constexpr int kCoilEvery = 3;          // ticks: coil view at ~10 Hz
constexpr int kSpectrumEvery = 10;     // ~3 Hz: a Welch run per shown channel each time
constexpr int kHealthEvery = 30;       // ~1 Hz
constexpr int kStatusEvery = 15;       // ~2 Hz

QString format_duration(double s) {
  const int t = static_cast<int>(s);
  return QString("%1:%2:%3")
      .arg(t / 3600, 2, 10, QChar('0'))
      .arg((t / 60) % 60, 2, 10, QChar('0'))
      .arg(t % 60, 2, 10, QChar('0'));
}

}  // namespace

LiveWorkspace::LiveWorkspace(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("metrack-studio");
  setObjectName("metrackStudio");
  setDockNestingEnabled(true);
  resize(1600, 1000);
  auto* placeholder = new QWidget(this);  // QMainWindow needs one; the docks are the views
  placeholder->setMaximumSize(0, 0);
  setCentralWidget(placeholder);
  placeholder->hide();

  source_panel_ = new SourcePanel(this);
  rig_view_ = new RigView(this);
  log_ = new QPlainTextEdit(this);
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(5000);
  log_->setObjectName("log");

  const Rig rig = sim::default_rig();
  grid_ = new DistanceGrid(rig, this);
  coil_panel_ = new CoilPanel(rig, this);
  spectrum_view_ = new SpectrumView(rig, rig.required_input_channels(), this);
  health_ = std::make_unique<live::ChannelHealth>(rig, rig.required_input_channels());
  health_panel_ = new HealthPanel(*health_, rig, this);
  pose_panel_ = new PosePanel(rig, this);
  rig_view_->setRig(rig, "the simulated rig (default; start to use it)");

  // The reference from motion capture belongs to the source's choices: same dock.
  lsl_reference_panel_ = new LslReferencePanel(this);
  auto* source_box = new QWidget(this);
  auto* source_layout = new QVBoxLayout(source_box);
  source_layout->setContentsMargins(0, 0, 0, 0);
  source_layout->addWidget(source_panel_);
  source_layout->addWidget(lsl_reference_panel_);
  source_layout->addStretch(1);
  source_dock_ = addDock("Source", "sourceDock", source_box, Qt::LeftDockWidgetArea);
  rig_dock_ = addDock("Rig", "rigDock", rig_view_, Qt::LeftDockWidgetArea);
  log_dock_ = addDock("Log", "logDock", log_, Qt::LeftDockWidgetArea);
  distance_dock_ = addDock("Distances", "distanceDock", grid_, Qt::RightDockWidgetArea);
  coil_dock_ = addDock("Coil currents", "coilDock", coil_panel_, Qt::RightDockWidgetArea);
  spectrum_dock_ = addDock("Spectra", "spectrumDock", spectrum_view_, Qt::RightDockWidgetArea);
  health_dock_ = addDock("Channel health", "healthDock", health_panel_, Qt::RightDockWidgetArea);
  pose_dock_ = addDock("Pose", "poseDock", pose_panel_, Qt::RightDockWidgetArea);
  // Default layout: source and rig tabbed above the log on the left; the
  // distances on top, the other live views tabbed below them.
  splitDockWidget(source_dock_, log_dock_, Qt::Vertical);
  tabifyDockWidget(source_dock_, rig_dock_);
  source_dock_->raise();
  splitDockWidget(distance_dock_, coil_dock_, Qt::Vertical);
  tabifyDockWidget(coil_dock_, spectrum_dock_);
  tabifyDockWidget(spectrum_dock_, health_dock_);
  tabifyDockWidget(health_dock_, pose_dock_);
  coil_dock_->raise();
  resizeDocks({source_dock_, distance_dock_}, {330, 1270}, Qt::Horizontal);
  resizeDocks({distance_dock_, coil_dock_}, {560, 380}, Qt::Vertical);
  resizeDocks({source_dock_, log_dock_}, {650, 250}, Qt::Vertical);

  // -- actions
  auto* file = menuBar()->addMenu("&File");
  auto* open_rig = file->addAction("Open rig…");
  connect(open_rig, &QAction::triggered, this, [this] {
    const QString f =
        QFileDialog::getOpenFileName(this, "Open rig", source_panel_->rigPath(), "Rig (*.json)");
    if (!f.isEmpty()) openRigFile(f);
  });
  // The rig Live runs (or would run): the simulated rig too, so that a new
  // user gets a rig file to edit without the command line.
  auto* save_rig = file->addAction("Save rig as…");
  save_rig->setObjectName("saveRigAs");
  connect(save_rig, &QAction::triggered, this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, "Save rig as", record_folder_ + "/rig.json",
                                                   "Rig (*.json)");
    // The dialog asked before it returned an existing file: replacing it is the answer.
    if (!f.isEmpty()) saveRigAs(f, QFileInfo::exists(f));
  });
  file->addSeparator();
  // The top-level window: the shell when embedded in it.
  file->addAction("Quit", QKeySequence::Quit, this, [this] { window()->close(); });

  auto* bar = addToolBar("Acquisition");
  bar->setObjectName("acquisitionToolBar");
  bar->setMovable(false);
  bar->setToolButtonStyle(Qt::ToolButtonTextOnly);
  start_action_ = bar->addAction("Start");
  start_action_->setObjectName("startAction");
  connect(start_action_, &QAction::triggered, this,
          [this] { running() ? requestStop() : (void)start(); });
  record_action_ = bar->addAction("Record…");
  record_action_->setObjectName("recordAction");
  connect(record_action_, &QAction::triggered, this,
          [this] { recording() ? stopRecording() : showRecordDialog(); });
  lsl_ = new LslControl(this);
  bar->addAction(lsl_->toggleAction());
  bar->addSeparator();
  bar->addWidget(new QLabel(" Event: ", this));
  event_label_ = new QLineEdit(this);
  event_label_->setPlaceholderText("speed change");
  event_label_->setMaximumWidth(220);
  bar->addWidget(event_label_);
  event_button_ = new QPushButton("Mark event", this);
  event_button_->setToolTip(
      "Adds an event with this label to the recording, at the newest frame's time");
  bar->addWidget(event_button_);
  auto mark = [this] {
    markEvent(event_label_->text().trimmed().isEmpty() ? "speed change"
                                                       : event_label_->text().trimmed());
  };
  connect(event_button_, &QPushButton::clicked, this, mark);
  connect(event_label_, &QLineEdit::returnPressed, this, mark);

  auto* acquisition = menuBar()->addMenu("&Acquisition");
  acquisition->addAction(start_action_);
  acquisition->addAction(record_action_);
  acquisition->addSeparator();
  acquisition->addAction(lsl_->toggleAction());
  acquisition->addAction(lsl_->settingsAction());
  auto* view = menuBar()->addMenu("&View");
  for (QDockWidget* d : {distance_dock_, spectrum_dock_, coil_dock_, health_dock_, pose_dock_,
                         rig_dock_, source_dock_, log_dock_})
    view->addAction(d->toggleViewAction());
  view->addSeparator();
  view->addAction("Tile all live views", this, &LiveWorkspace::tileViews);
  menus_ = {file, acquisition, view};

  state_label_ = new ElidedLabel({}, this);  // the source's description: long on small screens
  rate_label_ = new QLabel(this);
  drop_label_ = new QLabel(this);
  device_label_ = new QLabel(this);
  device_label_->setToolTip(
      "The latency the audio host reports for its input and output streams, and the blocks "
      "it lost (input overflows: samples never seen; output underflows: gaps on the coils). "
      "Also stored in every session (/device) and printed by metrack record.");
  record_label_ = new QLabel(this);
  disk_label_ = new QLabel(this);
  alarm_label_ = new QLabel(this);
  alarm_label_->setStyleSheet("QLabel { background: #c81e1e; color: white; padding: 1px 6px; }");
  alarm_label_->hide();
  statusBar()->addWidget(state_label_, 1);
  statusBar()->addPermanentWidget(alarm_label_);
  statusBar()->addPermanentWidget(lsl_->statusLabel());
  statusBar()->addPermanentWidget(rate_label_);
  statusBar()->addPermanentWidget(drop_label_);
  statusBar()->addPermanentWidget(device_label_);
  statusBar()->addPermanentWidget(record_label_);
  statusBar()->addPermanentWidget(disk_label_);

  connect(source_panel_, &SourcePanel::message, this, &LiveWorkspace::log);
  connect(lsl_, &LslControl::message, this, &LiveWorkspace::log);
  connect(lsl_, &LslControl::failed, this, [this](const QString& why) { reportError("Stream to LSL", why); });
  connect(source_panel_, &SourcePanel::rigPathChanged, this, [this](const QString& p) {
    if (!p.isEmpty() && QFileInfo(p).isFile() && !running()) openRigFile(p);
  });
  timer_.setParent(this);  // in the object tree: `metrack-studio --stats` counts it
  connect(&timer_, &QTimer::timeout, this, &LiveWorkspace::tick);

  // The layout and choices of the last run (read here, not in the widgets).
  QSettings settings;
  restoreGeometry(settings.value("window/geometry").toByteArray());
  restoreState(settings.value("window/state").toByteArray());
  record_folder_ = settings
                       .value("record/folder",
                              QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation))
                       .toString();
  if (record_folder_.isEmpty() || !QFileInfo(record_folder_).isDir())
    record_folder_ = QDir::homePath();
  grid_->setWindowSeconds(settings.value("distances/window_s", 10.0).toDouble());
  spectrum_view_->setAverageSeconds(settings.value("spectra/average_s", 2.0).toDouble());
  // The calibration Live ran with, if its file is still there.
  const QString calibration = settings.value("live/calibration").toString();
  if (!calibration.isEmpty() && QFileInfo(calibration).isFile()) {
    source_panel_->setCalibrationPath(calibration);
    source_panel_->setEstimator(settings.value("live/estimator").toString());
  }

  // Precise: a coarse timer may fire up to 5 % early, above the 30 Hz promise.
  timer_.setTimerType(Qt::PreciseTimer);
  timer_.start(kRedrawIntervalMs);
  updateActions();
  updateStatus();
  log("metrack-studio ready. Choose a source and press Start.");
}

LiveWorkspace::~LiveWorkspace() {
  timer_.stop();
  acquisition_.stop();  // closes a recording, if any
}

QDockWidget* LiveWorkspace::addDock(const QString& title, const QString& name, QWidget* w,
                                 Qt::DockWidgetArea area) {
  auto* d = new QDockWidget(title, this);
  d->setObjectName(name);
  d->setWidget(w);
  d->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable |
                 QDockWidget::DockWidgetClosable);
  addDockWidget(area, d);
  return d;
}

QDockWidget* LiveWorkspace::dock(const QString& object_name) const {
  return findChild<QDockWidget*>(object_name);
}

void LiveWorkspace::replaceDockWidget(QDockWidget* dock, QWidget* w) {
  QWidget* old = dock->widget();
  dock->setWidget(w);
  if (old) old->deleteLater();
}

void LiveWorkspace::buildViews(const Rig& rig, int input_channels) {
  const double window_s = grid_ ? grid_->windowSeconds() : 10.0;
  const double average_s = spectrum_view_ ? spectrum_view_->averageSeconds() : 2.0;
  std::vector<int> chosen =
      spectrum_view_ ? spectrum_view_->selectedChannels() : std::vector<int>{};
  const int channels = std::max(input_channels, rig.required_input_channels());

  grid_ = new DistanceGrid(rig, this);
  grid_->setWindowSeconds(window_s);
  replaceDockWidget(distance_dock_, grid_);
  coil_panel_ = new CoilPanel(rig, this);
  replaceDockWidget(coil_dock_, coil_panel_);
  coil_monitor_ = std::make_unique<live::CoilMonitor>(rig);
  logged_coil_state_.assign(static_cast<std::size_t>(rig.coil_count()), live::CoilState::kLearning);
  health_ = std::make_unique<live::ChannelHealth>(rig, channels);
  health_panel_ = new HealthPanel(*health_, rig, this);
  replaceDockWidget(health_dock_, health_panel_);
  pose_panel_ = new PosePanel(rig, this);
  replaceDockWidget(pose_dock_, pose_panel_);

  live::SpectrumConfig sc = live::spectrum_config_for(rig);
  spectrum_ = std::make_unique<live::SpectrumMonitor>(sc);
  health_spectrum_ = std::make_unique<live::SpectrumMonitor>(live::health_spectrum_config(rig));
  health_spectrum_->set_channels(health_->monitored_channels());

  spectrum_view_ = new SpectrumView(rig, channels, this);
  replaceDockWidget(spectrum_dock_, spectrum_view_);
  connect(spectrum_view_, &SpectrumView::channelsChanged, this,
          [this](const std::vector<int>& ch) { spectrum_->set_channels(ch); });
  connect(spectrum_view_, &SpectrumView::averagingChanged, this,
          [this](double s) { spectrum_->set_average_s(s); });
  spectrum_view_->setAverageSeconds(average_s);
  spectrum_->set_average_s(spectrum_view_->averageSeconds());
  chosen.erase(std::remove_if(chosen.begin(), chosen.end(), [&](int c) { return c >= channels; }),
               chosen.end());
  if (chosen.empty() && !rig.sensors.empty())
    for (const auto& e : rig.sensors.front().elements) chosen.push_back(e.input_channel);
  spectrum_view_->setSelectedChannels(chosen);  // emits channelsChanged
}

void LiveWorkspace::clearViews() {
  last_ = FrameResult{};
  grid_->clear();
  if (coil_monitor_) coil_monitor_->reset();
  coil_panel_->clear();
  std::fill(logged_coil_state_.begin(), logged_coil_state_.end(), live::CoilState::kLearning);
  if (health_) health_->clear();
  if (pose_panel_) pose_panel_->clear();
  if (spectrum_) spectrum_->clear();
  if (health_spectrum_) health_spectrum_->clear();
}

bool LiveWorkspace::ask(const QString& title, const QString& text) {
  if (ask_) return ask_(title, text);
  return QMessageBox::question(this, title, text, QMessageBox::Yes | QMessageBox::No,
                               QMessageBox::No) == QMessageBox::Yes;
}

bool LiveWorkspace::running() const {
  return acquisition_.running();
}

bool LiveWorkspace::start() {
  if (running()) return true;
  stop();
  // A "Play from here" replay is this one run (playSession); any other start
  // runs the source panel's choice.
  const std::optional<io::SourceOptions> play = std::exchange(pending_play_, std::nullopt);
  playing_session_ = play.has_value();
  try {
    // The chosen calibration; without one a replayed session's own is applied
    // again (as the CLI does), so the replay shows what was recorded.
    acquisition_.open(play ? *play : source_panel_->options(),
                      play ? std::string() : source_panel_->calibrationPath().toStdString());
    const QString estimator = play ? QString() : source_panel_->estimator();
    if (!estimator.isEmpty())
      acquisition_.set_estimator(estimator::parse_estimator(estimator.toStdString()));
  } catch (const std::exception& e) {
    reportError("Cannot open the source", QString::fromUtf8(e.what()));
    return false;
  }
  const io::ResolvedCalibration& cal = acquisition_.calibration();
  if (!cal.rig_mismatch.empty() &&
      !ask("Calibration of another rig",
           QString::fromStdString(cal.rig_mismatch) + ".\n\nApply it anyway?")) {
    log("Not started: " + QString::fromStdString(cal.rig_mismatch));
    return false;
  }
  for (const auto& w : cal.warnings) log("Warning: " + QString::fromStdString(w));
  next_replay_event_ = 0;
  if (!startEngine()) return false;
  {
    // A replay from part-way passes only the events after its start.
    const io::Source& s = acquisition_.source();
    const double start_s = static_cast<double>(s.first_sample) / s.rig.sample_rate_hz;
    while (next_replay_event_ < s.replayed_events.size() &&
           s.replayed_events[next_replay_event_].time_s < start_s)
      ++next_replay_event_;
  }
  const io::Source& source = acquisition_.source();
  buildViews(source.rig, source.device->info().input_channels);
  startLslReference();
  rig_view_->setRig(source.rig, QString::fromStdString(source.label));
  lsl_->runStarted(source.rig, estimator::estimator_name(acquisition_.estimator()), cal.text);
  setWindowTitle("metrack-studio — " + QString::fromStdString(source.label));
  const QString from =
      source.first_sample > 0
          ? QString(" from %1 s (read from %2 s: the window and the equalizer settle first)")
                .arg(source_panel_->options().replay_from_s.value_or(0.0), 0, 'f', 2)
                .arg(static_cast<double>(source.first_sample) / source.rig.sample_rate_hz, 0, 'f',
                     2)
          : QString();
  log("Started " + QString::fromStdString(source.label) + from +
      (!cal.applied() ? QString(", uncalibrated")
       : source_panel_->calibrationPath().isEmpty()
           ? QString(", with the session's own calibration")
           : ", calibrated with " + QString::fromStdString(cal.origin)) +
      (acquisition_.estimator() == estimator::Estimator::kPrecise
           ? QString(", precise estimator (every result 53 ms later)")
           : QString(", paper estimator")));
  updateActions();
  updateStatus();
  return true;
}

bool LiveWorkspace::playSession(const QString& path, double from_s) {
  if (recording()) {
    reportError("Cannot replay", "A recording is running: stop it first.");
    return false;
  }
  stop();
  io::SourceOptions o;
  o.kind = io::SourceKind::kReplay;
  o.replay_path = path.toStdString();
  o.real_time = true;
  if (from_s > 0.0) o.replay_from_s = from_s;
  pending_play_ = o;
  // The session's own calibration, as it was recorded; Live's own stays chosen.
  const QString own = source_panel_->calibrationPath();
  log("Playing " + path + " from Review with the session's own calibration. Live's own source" +
      (own.isEmpty() ? QString() : " and calibration (" + own + ")") +
      " stay chosen: Start runs them again.");
  return start();
}

bool LiveWorkspace::applyCalibration(const QString& path) {
  const QString before_path = source_panel_->calibrationPath();
  const QString before_estimator = source_panel_->estimator();
  const bool was_running = running() && !playing_session_;
  if (recording()) {
    reportError("Apply the calibration", "A recording is running: stop it first.");
    return false;
  }
  stop();
  source_panel_->setCalibrationPath(path);
  source_panel_->setEstimator({});  // the calibration's own
  if (start()) return true;
  // Declined or not opened: Live as it was.
  source_panel_->setCalibrationPath(before_path);
  source_panel_->setEstimator(before_estimator);
  log("Kept " + (before_path.isEmpty() ? QString("running uncalibrated")
                                       : "the calibration " + before_path) +
      (was_running ? QString() : QString(" (stopped, as before)")));
  if (was_running) start();
  return false;
}

bool LiveWorkspace::startEngine() {
  try {
    acquisition_.start();
  } catch (const std::exception& e) {
    reportError("Cannot start the source", QString::fromUtf8(e.what()));
    updateActions();
    return false;
  }
  resetRate();
  return true;
}

void LiveWorkspace::resetRate() {
  rate_since_ = std::chrono::steady_clock::now();
  rate_frames_ = 0;
  frame_rate_hz_ = 0.0;
}

void LiveWorkspace::stop() {
  if (!acquisition_.engine()) return;
  const bool was = running() || acquisition_.stopping();
  const bool had_recording = recording();
  tick();  // what the engine published before it stops
  acquisition_.stop();
  tick();
  if (had_recording && acquisition_.last_recording()) {
    lsl_->markStop("session stop: " + acquisition_.last_recording()->end_reason,
                   acquisition_.last_recording()->frames);
    logRecording(*acquisition_.last_recording());
  }
  lsl_->runStopped();
  if (was) log("Stopped.");
  updateActions();
  updateStatus();
}

void LiveWorkspace::requestStop() {
  if (!running()) return;
  acquisition_.request_stop();  // fade-out and the session's close run off the GUI thread
  log("Stopping…");
  updateActions();
}

void LiveWorkspace::tick() {
  io::Engine* engine = acquisition_.engine();
  if (!engine || !grid_) return;
  // An asynchronous stop owns the engine until it is done: poll() says when.
  if (acquisition_.stopping()) {
    const io::AcquisitionEvent ev = acquisition_.poll();
    if (ev.kind != io::AcquisitionEvent::Kind::kNone) onAcquisitionEvent(ev);
    return;
  }
  const int got =
      engine->poll_results([this](const FrameResult& r, const std::vector<double>& reference) {
        grid_->append(r, reference);
        // Not the streams' start: the carriers are still coming (kCoilStartupS).
        if (coil_monitor_ && r.time_s >= live::kCoilStartupS) {
          coil_monitor_->push(r);
          if (r.window_full) coil_panel_->append(r.time_s, *coil_monitor_);
        }
        if (health_) health_->push(r);
        lsl_->pushResult(r);
        last_ = r;
        if (observer_) observer_(r, reference);
        if (lsl_reference_) lsl_reference_->push(r);
      });
  pollLslReference();
  markReplayedEvents(last_.time_s);
  engine->poll_raw([this](const float* raw, int frames, int channels) {
    if (spectrum_) spectrum_->push(raw, frames, channels);
    if (health_spectrum_) health_spectrum_->push(raw, frames, channels);
  });
  ++ticks_;
  if (got > 0 && on_screen(grid_)) grid_->refresh();
  if (ticks_ % kCoilEvery == 0 && got > 0 && on_screen(pose_panel_) && last_.window_full)
    pose_panel_->show(last_);
  if (ticks_ % kCoilEvery == 0 && coil_monitor_) {
    if (got > 0) coil_panel_->refresh(*coil_monitor_);
    for (int j = 0; j < coil_monitor_->coil_count(); ++j) {
      const live::CoilState s = coil_monitor_->reading(j).state;
      auto& logged = logged_coil_state_[static_cast<std::size_t>(j)];
      if (s == logged) continue;
      const bool alarm = coil_monitor_->reading(j).alarm();
      const bool was_alarm = logged == live::CoilState::kSilent || logged == live::CoilState::kOffBand;
      if (alarm || was_alarm) log(QString::fromStdString(coil_monitor_->describe(j)));
      // On the LSL events stream as `record` words them, at the newest frame's time.
      if (alarm != was_alarm)
        lsl_->pushEvent(last_.time_s, (alarm ? "coil alarm: " : "coil back to normal: ") +
                                          coil_monitor_->describe(j));
      logged = s;
    }
  }
  if (ticks_ % kSpectrumEvery == 0 && spectrum_ && on_screen(spectrum_view_) &&
      spectrum_->compute())
    spectrum_view_->showSpectra(*spectrum_);
  if (ticks_ % kHealthEvery == 0 && health_ && on_screen(health_panel_)) {
    if (health_spectrum_ && health_spectrum_->compute()) health_->update_snr(*health_spectrum_);
    health_panel_->refresh(*health_);
  }
  if (ticks_ % kStatusEvery == 0) updateStatus();
  const io::AcquisitionEvent ev = acquisition_.poll();
  if (ev.kind != io::AcquisitionEvent::Kind::kNone) {
    tick();  // what it published before it stopped
    // A fast replay outruns the view (results it cannot draw are dropped),
    // but a replay that reached its end has passed every event.
    if (ev.kind == io::AcquisitionEvent::Kind::kEnded)
      markReplayedEvents(std::numeric_limits<double>::infinity());
    onAcquisitionEvent(ev);
  }
}

QString LiveWorkspace::statusText() const {
  return QStringList{
      state_label_->text(),  alarm_label_->isVisible() ? alarm_label_->text() : QString(),
      lsl_->statusText(),
      rate_label_->text(),   drop_label_->text(),
      device_label_->text(), record_label_->text(),
      disk_label_->text()}
      .join(" | ");
}

void LiveWorkspace::updateStatus() {
  const auto now = std::chrono::steady_clock::now();
  io::EngineStats st;
  if (acquisition_.engine()) st = acquisition_.engine()->stats();
  const io::Source& source = acquisition_.source();
  const bool run = running();
  if (run) {
    const double dt = std::chrono::duration<double>(now - rate_since_).count();
    if (dt >= 0.4) {
      frame_rate_hz_ = static_cast<double>(st.frames_processed - rate_frames_) / dt;
      rate_frames_ = st.frames_processed;
      rate_since_ = now;
    }
  } else {
    frame_rate_hz_ = 0.0;
  }
  const bool precise = acquisition_.estimator() == estimator::Estimator::kPrecise;
  state_label_->setText(run ? (recording() ? "● recording: " : "▶ running: ") +
                                  QString::fromStdString(source.label) +
                                  (precise ? QString(" · precise estimator, 53 ms later")
                                           : QString(" · paper estimator"))
                            : QStringLiteral("■ stopped"));
  // A (re)start has delivered nothing yet: an audio interface takes 1-3 s
  // (docs/dev/decisions/0002-recording-restarts-the-engine.md).
  const bool waiting = run && st.frames_processed == 0;
  rate_label_->setText(waiting ? QStringLiteral("waiting for the first frames…")
                               : QString("%1 frames/s").arg(frame_rate_hz_, 0, 'f', 1));
  rate_label_->setToolTip(
      waiting ? QStringLiteral("The streams (re)started: a recording starts and ends by restarting "
                               "them, so that the session begins at sample 0 and its replay "
                               "reproduces it. An audio interface takes 1-3 s to deliver again; "
                               "the views start afresh.")
              : QString());
  drop_label_->setText(QString("dropped: %1 frames · %2 results not drawn")
                           .arg(st.overruns)
                           .arg(st.results_dropped));
  drop_label_->setStyleSheet(st.overruns > 0 ? "color: #c81e1e" : "");
  updateDeviceLabel();
  if (recording()) {
    const double rec_s =
        static_cast<double>(st.frames_recorded) * source.rig.frame_size / source.rig.sample_rate_hz;
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(acquisition_.target()->path(), ec);
    record_label_->setText(
        QString("REC %1 · %2")
            .arg(format_duration(rec_s), format_bytes(ec ? 0.0 : static_cast<double>(bytes))));
    record_label_->setStyleSheet("QLabel { color: #c81e1e; font-weight: bold; }");
  } else {
    record_label_->setText("not recording");
    record_label_->setStyleSheet("");
  }
  std::error_code ec;
  const auto space = std::filesystem::space(record_folder_.toStdString(), ec);
  disk_label_->setText(
      ec ? QString("free disk: ?")
         : QString("free: %1").arg(format_bytes(static_cast<double>(space.available))));
  disk_label_->setToolTip(record_folder_);
  QStringList alarms;
  if (coil_monitor_ && run)
    for (int j = 0; j < coil_monitor_->coil_count(); ++j)
      if (coil_monitor_->reading(j).alarm())
        alarms << QString::fromStdString(coil_monitor_->coil_name(j));
  lsl_->refresh();
  alarm_label_->setText("COIL ALARM: " + alarms.join(", "));
  alarm_label_->setVisible(!alarms.isEmpty());
}

void LiveWorkspace::updateDeviceLabel() {
  const io::Source& source = acquisition_.source();
  if (!source.device) {
    device_label_->clear();
    return;
  }
  const io::DeviceHealth h = source.device->health();
  const auto ms = [](const std::optional<double>& s) {
    return s ? QString::number(1e3 * *s, 'f', 1) + " ms" : QStringLiteral("?");
  };
  const QString latency =
      h.input_latency_s || h.output_latency_s
          ? QString("latency in %1 / out %2").arg(ms(h.input_latency_s), ms(h.output_latency_s))
          : QStringLiteral("no audio host latency");
  const std::uint64_t lost = h.input_overflows + h.output_underflows;
  device_label_->setText(QString("%1 · xruns %2 in / %3 out")
                             .arg(latency)
                             .arg(h.input_overflows)
                             .arg(h.output_underflows));
  device_label_->setStyleSheet(lost > 0 ? "color: #c81e1e" : "");
}

void LiveWorkspace::updateActions() {
  const bool run = running(), busy = stopping();
  start_action_->setText(busy ? "Stopping…" : run ? "Stop" : "Start");
  start_action_->setEnabled(!busy);
  record_action_->setText(recording() ? "Stop recording" : "Record…");
  record_action_->setEnabled(!busy);
  event_button_->setEnabled(recording() && !busy);
  event_label_->setEnabled(recording() && !busy);
  source_panel_->setLocked(run || busy);
  lsl_reference_panel_->setEnabled(!(run || busy));
}

void LiveWorkspace::startLslReference() {
  lsl_reference_.reset();
  grid_->setExternalReference(false);
  if (!lsl_reference_panel_->wanted()) return;
  const Rig& rig = acquisition_.source().rig;
  const std::string fingerprint = rig_fingerprint(rig);
  if (lsl_reference_panel_->map().isEmpty())
    lsl_reference_panel_->setMap(LslReferencePanel::rememberedMap(fingerprint));
  try {
    lsl_reference_ = std::make_unique<io::LiveReferenceFeed>(lsl_reference_panel_->options(), rig);
  } catch (const std::exception& e) {
    lsl_reference_panel_->setStatus(QString::fromUtf8(e.what()), true);
    log("Reference from motion capture: " + QString::fromUtf8(e.what()) + " (the source's own is shown)");
    return;
  }
  LslReferencePanel::rememberMap(fingerprint, lsl_reference_panel_->map());
  grid_->setExternalReference(true);
  log("Reference from LSL stream '" + QString::fromStdString(lsl_reference_->info().name) + "' (" +
      lsl_reference_panel_->map() + ")");
}

void LiveWorkspace::pollLslReference() {
  if (!lsl_reference_) return;
  for (const io::LiveReferenceFeed::Ready& r : lsl_reference_->take())
    grid_->appendReference(r.time_s, r.reference_m, r.error_m);
  if (ticks_ % 30 == 0) {
    const std::string status = lsl_reference_->status();
    lsl_reference_panel_->setStatus(QString::fromStdString(status),
                                    status.rfind(lsl_reference_->info().name + ":", 0) != 0);
  }
}

void LiveWorkspace::openRigFile(const QString& path) {
  try {
    const Rig rig = io::read_rig_file(path.toStdString());
    rig_view_->setRig(rig, path);
    rig_dock_->show();
    rig_dock_->raise();
    if (source_panel_->rigPath() != path) source_panel_->setRigPath(path);
    log("Rig " + path + " opened");
  } catch (const std::exception& e) {
    reportError("Cannot open the rig", QString::fromUtf8(e.what()));
  }
}

bool LiveWorkspace::saveRigAs(const QString& path, bool replace) {
  try {
    // The running source's rig; stopped, the one the source panel would open
    // (opening a source starts nothing).
    const Rig rig = acquisition_.is_open() ? acquisition_.source().rig
                                           : io::open_source(source_panel_->options()).rig;
    // Never over the rig file the source reads; over another file only when asked.
    std::vector<std::string> inputs;
    if (!source_panel_->rigPath().isEmpty()) inputs.push_back(source_panel_->rigPath().toStdString());
    io::write_rig_file(path.toStdString(), rig, inputs, replace);
    log("Rig saved to " + path);
    return true;
  } catch (const std::exception& e) {
    reportError("Cannot save the rig", QString::fromUtf8(e.what()));
    return false;
  }
}

void LiveWorkspace::tileViews() {
  for (QDockWidget* d : {distance_dock_, spectrum_dock_, coil_dock_, health_dock_}) {
    d->setFloating(false);
    d->show();
  }
  // The source, rig and log make room (View menu brings them back).
  for (QDockWidget* d : {source_dock_, rig_dock_, log_dock_}) d->hide();
  addDockWidget(Qt::RightDockWidgetArea, distance_dock_);
  splitDockWidget(distance_dock_, spectrum_dock_, Qt::Horizontal);
  // Coils and health side by side below the spectra: three views one above
  // the other did not fit a 768 px screen (decision 0043).
  splitDockWidget(spectrum_dock_, coil_dock_, Qt::Vertical);
  splitDockWidget(coil_dock_, health_dock_, Qt::Horizontal);
  pose_dock_->setFloating(false);
  tabifyDockWidget(health_dock_, pose_dock_);
  health_dock_->raise();
  resizeDocks({distance_dock_, spectrum_dock_}, {width() * 48 / 100, width() * 52 / 100},
              Qt::Horizontal);
  resizeDocks({spectrum_dock_, coil_dock_}, {40, 60}, Qt::Vertical);
}

void LiveWorkspace::reportError(const QString& title, const QString& message) {
  last_error_ = message;
  log("ERROR: " + title + ": " + message);
  // Non-modal: acquisition and the GUI go on while the message is shown.
  if (!error_box_) {
    error_box_ = new QMessageBox(QMessageBox::Critical, title, message, QMessageBox::Ok, this);
    error_box_->setWindowModality(Qt::NonModal);
  }
  error_box_->setWindowTitle(title);
  error_box_->setText(message);
  error_box_->show();
  error_box_->raise();
}

void LiveWorkspace::log(const QString& line) {
  log_->appendPlainText(QDateTime::currentDateTime().toString("HH:mm:ss  ") + line);
}

void LiveWorkspace::closeEvent(QCloseEvent* event) {
  if (recording()) {
    const bool ok =
        confirm_close_
            ? confirm_close_()
            : QMessageBox::question(
                  this, "Recording",
                  "A recording is running. Stop it, close the session file and quit?",
                  QMessageBox::Yes | QMessageBox::No, QMessageBox::No) == QMessageBox::Yes;
    if (!ok) {
      event->ignore();
      return;
    }
  }
  stop();  // closes the session, if any, before the window goes
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState());
  settings.setValue("record/folder", record_folder_);
  settings.setValue("distances/window_s", grid_->windowSeconds());
  settings.setValue("spectra/average_s", spectrum_view_->averageSeconds());
  settings.setValue("live/calibration", source_panel_->calibrationPath());
  settings.setValue("live/estimator", source_panel_->estimator());
  event->accept();
}

}  // namespace metrack::ui
