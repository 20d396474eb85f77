#include "ui/characterize/characterize_workspace.h"

#include <QCloseEvent>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QHeaderView>
#include <QMenuBar>
#include <QMessageBox>
#include <QRegularExpression>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>

#include "core/characterization/averaging.h"
#include "core/characterization/workbench_view.h"
#include "core/error.h"
#include "io/rig_json.h"
#include "ui/characterize/bench_setup_panel.h"
#include "ui/plots/plot_widget.h"

namespace metrack::ui {

namespace {

const QColor kMe("#1f77b4"), kReference("#d62728"), kPrevious("#7f7f7f"), kBandpass("#ff7f0e"),
    kSweep("#2ca02c"), kRefined("#9467bd"), kCarrier("#555555");
constexpr double kAsdLow_hz = 6500.0, kAsdHigh_hz = 8500.0;
constexpr double kTransferLow_hz = 7300.0, kTransferHigh_hz = 7900.0;
const std::vector<double> kCarriers_hz = {7425.0, 7475.0, 7525.0, 7575.0, 7625.0, 7675.0};

QString state_name(CharacterizeWorkspace::QueueItem::State s) {
  using S = CharacterizeWorkspace::QueueItem::State;
  switch (s) {
    case S::kPending:
      return "pending";
    case S::kMeasuring:
      return "averaging";
    case S::kFitting:
      return "fitting";
    case S::kFitted:
      return "fitted";
    case S::kFailed:
      return "failed";
  }
  return {};
}

PlotWidget* make_plot(const QString& y_label, QWidget* parent) {
  auto* p = new PlotWidget(parent);
  p->setXLabel("frequency (Hz)");
  p->setYLabel(y_label);
  p->setInteractive(true);
  p->setLegendVisible(true);
  return p;
}

}  // namespace

CharacterizeWorkspace::CharacterizeWorkspace(QWidget* parent) : QMainWindow(parent) {
  setObjectName("characterizeWorkspace");
  setWindowTitle("metrack-studio — Characterize");
  setDockNestingEnabled(true);

  // -- live views (central): ASDs, |H1|, phase, coherence
  auto* central = new QSplitter(Qt::Vertical, this);
  asd_plot_ = make_plot("ASD (V/√Hz)", central);
  asd_plot_->setLogY(true);
  asd_plot_->setXRange(kAsdLow_hz, kAsdHigh_hz);
  asd_plot_->setYAuto(true);
  asd_me_ = asd_plot_->addStaticCurve(kMe, "ME element");
  asd_ref_ = asd_plot_->addStaticCurve(kReference, "reference");
  magnitude_plot_ = make_plot("|H₁| (dB re 1 V/T)", central);
  magnitude_plot_->setXRange(kTransferLow_hz, kTransferHigh_hz);
  magnitude_plot_->setYAuto(true, 10.0);
  mag_ = magnitude_plot_->addStaticCurve(kMe, "measured");
  mag_prev_ = magnitude_plot_->addStaticCurve(kPrevious, "previous characterization");
  phase_plot_ = make_plot("phase of H₁ (°)", central);
  phase_plot_->setXRange(kTransferLow_hz, kTransferHigh_hz);
  phase_plot_->setYRange(-180.0, 180.0);
  phase_ = phase_plot_->addStaticCurve(kMe, "phase");
  phase_plot_->setLegendVisible(false);
  coherence_plot_ = make_plot("coherence γ²", central);
  coherence_plot_->setXRange(kTransferLow_hz, kTransferHigh_hz);
  coherence_plot_->setYRange(0.0, 1.02);
  coh_ = coherence_plot_->addStaticCurve(kMe, "γ²");
  coherence_plot_->setLegendVisible(false);
  for (PlotWidget* p : {magnitude_plot_, phase_plot_, coherence_plot_})
    for (const double f : kCarriers_hz) p->addVerticalMarker(f, kCarrier, {}, Qt::DotLine);
  // Four plots of at least PlotWidget's minimum height do not fit a 700 px
  // screen beside the queue: the column scrolls there.
  auto* central_scroll = new QScrollArea(this);
  central_scroll->setObjectName("spectraScroll");
  central_scroll->setFrameShape(QFrame::NoFrame);
  central_scroll->setWidgetResizable(true);
  central_scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  central_scroll->setWidget(central);
  setCentralWidget(central_scroll);

  // -- docks
  setup_ = new BenchSetupPanel(this);
  auto* scroll = new QScrollArea(this);
  scroll->setWidget(setup_);
  scroll->setWidgetResizable(true);
  scroll->setMinimumWidth(setup_->minimumSizeHint().width() + 24);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  QDockWidget* setup_dock = addDock("Setup", "setupDock", scroll, Qt::LeftDockWidgetArea);

  auto* fit = new QSplitter(Qt::Vertical, this);
  fit_plot_ = make_plot("level (dB re peak)", fit);
  fit_plot_->setXRange(7400.0, 7700.0);
  fit_plot_->setYAuto(true, 10.0);
  fit_measured_ = fit_plot_->addStaticCurve(kMe, "measured");
  fit_bandpass_ = fit_plot_->addStaticCurve(kBandpass, "band-pass fit");
  fit_sweep_ = fit_plot_->addStaticCurve(kSweep, "sweep fit");
  fit_refined_ = fit_plot_->addStaticCurve(kRefined, "refined");
  fit_prev_ = fit_plot_->addStaticCurve(kPrevious, "previous characterization");
  for (const double f : kCarriers_hz) fit_plot_->addVerticalMarker(f, kCarrier, {}, Qt::DotLine);
  residual_plot_ = make_plot("residual (dB)", fit);
  residual_plot_->setXRange(7400.0, 7700.0);
  residual_plot_->setYAuto(true, 1.0);
  residual_ = residual_plot_->addStaticCurve(kRefined, "refined − measured");
  residual_plot_->addHorizontalMarker(0.0, kCarrier, {}, Qt::SolidLine);
  fit->setStretchFactor(0, 3);
  fit->setStretchFactor(1, 1);
  QDockWidget* fit_dock = addDock("Fit (Figure 3)", "fitDock", fit, Qt::RightDockWidgetArea);

  table_ = new QTableWidget(0, 12, this);
  table_->setObjectName("queueTable");
  table_->setHorizontalHeaderLabels({"element", "state", "fc (Hz)", "fb (Hz)", "G (dB)", "S (kV/T)",
                                     "Δfc (Hz)", "ΔS (%)", "error (dB)", "γ² at fc",
                                     "carrier phases (°)", "session / message"});
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->verticalHeader()->hide();
  table_->setMinimumHeight(100);  // its header and three rows
  QDockWidget* queue_dock =
      addDock("Queue and results", "queueDock", table_, Qt::BottomDockWidgetArea);

  log_ = new QPlainTextEdit(this);
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(2000);
  QDockWidget* log_dock = addDock("Log", "logDock", log_, Qt::BottomDockWidgetArea);
  tabifyDockWidget(queue_dock, log_dock);
  queue_dock->raise();
  resizeDocks({setup_dock, fit_dock}, {330, 420}, Qt::Horizontal);
  resizeDocks({queue_dock}, {230}, Qt::Vertical);

  // -- actions
  auto* bar = addToolBar("Characterization");
  bar->setObjectName("characterizeToolBar");
  bar->setMovable(false);
  bar->setToolButtonStyle(Qt::ToolButtonTextOnly);
  start_action_ = bar->addAction("Start noise");
  start_action_->setObjectName("startNoiseAction");
  connect(start_action_, &QAction::triggered, this, [this] { (void)start(); });
  fit_action_ = bar->addAction("Stop && fit");
  fit_action_->setObjectName("fitAction");
  connect(fit_action_, &QAction::triggered, this, [this] { (void)stopAndFit(); });
  reset_action_ = bar->addAction("Reset averages");
  connect(reset_action_, &QAction::triggered, this, &CharacterizeWorkspace::resetAverages);
  bar->addSeparator();
  readiness_ = new QProgressBar(this);
  readiness_->setObjectName("readiness");
  readiness_->setRange(0, 100);
  readiness_->setValue(0);
  readiness_->setMinimumWidth(260);
  readiness_->setFormat("averaging: no data");
  readiness_->setToolTip(
      "Random error ε of |H₁| over 7.4–7.7 kHz, ε = √((1−γ²)/(2nγ²)); ready when ε < 5 %");
  bar->addWidget(readiness_);
  averages_label_ = new QLabel(this);
  bar->addWidget(averages_label_);
  bar->addSeparator();
  write_action_ = bar->addAction("Write into rig…");
  write_action_->setObjectName("writeRigAction");
  connect(write_action_, &QAction::triggered, this, [this] {
    if (!rig_) {
      const QString f =
          QFileDialog::getOpenFileName(this, "Rig to write into", rig_path_, "Rig (*.json)");
      if (f.isEmpty() || !openRig(f)) return;
    }
    QMessageBox box(QMessageBox::Question, "Write into rig",
                    "Write the fitted elements that pass the quality gates into " + rig_path_ +
                        "?\nReplacing it keeps the old rig as a backup beside it.",
                    QMessageBox::NoButton, this);
    QPushButton* as_new = box.addButton("Save as a new rig…", QMessageBox::AcceptRole);
    QPushButton* replace = box.addButton("Replace (keep a backup)", QMessageBox::DestructiveRole);
    box.addButton(QMessageBox::Cancel);
    box.exec();
    if (box.clickedButton() == static_cast<QAbstractButton*>(replace)) {
      writeIntoRig({});
    } else if (box.clickedButton() == static_cast<QAbstractButton*>(as_new)) {
      // A new name beside the rig, never the rig's own (that is "Replace").
      const QFileInfo rig(rig_path_);
      QString proposed = rig.dir().filePath(rig.completeBaseName() + "-characterized.json");
      for (int n = 2; QFileInfo::exists(proposed); ++n)
        proposed = rig.dir().filePath(rig.completeBaseName() + "-characterized-" +
                                      QString::number(n) + ".json");
      const QString out = QFileDialog::getSaveFileName(this, "New rig", proposed, "Rig (*.json)");
      if (!out.isEmpty()) writeIntoRig(out);
    }
  });

  auto* file = menuBar()->addMenu("&File");
  file->addAction("Open rig…", this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, "Open rig", rig_path_, "Rig (*.json)");
    if (!f.isEmpty()) openRig(f);
  });
  file->addAction("Compare with a characterization session…", this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, "Earlier characterization", record_folder_,
                                                   "Characterization sessions (*.h5)");
    if (!f.isEmpty()) compareWithSession(f);
  });
  file->addAction("Session folder…", this, [this] {
    const QString d =
        QFileDialog::getExistingDirectory(this, "Characterization sessions", record_folder_);
    if (!d.isEmpty()) {
      record_folder_ = d;
      log("sessions go to " + d);
    }
  });
  file->addSeparator();
  file->addAction("Quit", QKeySequence::Quit, this, [this] { window()->close(); });
  auto* bench_menu = menuBar()->addMenu("&Bench");
  bench_menu->addAction(start_action_);
  bench_menu->addAction(fit_action_);
  bench_menu->addAction(reset_action_);
  auto* record = bench_menu->addAction("Record characterization sessions");
  record->setCheckable(true);
  record->setChecked(record_sessions_);
  connect(record, &QAction::toggled, this, [this](bool on) { record_sessions_ = on; });
  bench_menu->addSeparator();
  auto* queue_menu = bench_menu->addMenu("Queue");
  for (int s = 0; s < 4; ++s)
    queue_menu->addAction(QString("Sensor S%1 (X, Y, Z)").arg(s), this, [this, s] {
      queueElements({QString("S%1-X").arg(s), QString("S%1-Y").arg(s), QString("S%1-Z").arg(s)});
    });
  queue_menu->addAction("All twelve elements", this, [this] {
    QStringList all;
    for (int s = 0; s < 4; ++s)
      for (const char* a : {"X", "Y", "Z"}) all << QString("S%1-%2").arg(s).arg(a);
    queueElements(all);
  });
  bench_menu->addAction(write_action_);
  auto* view = menuBar()->addMenu("&View");
  for (QDockWidget* d : {setup_dock, fit_dock, queue_dock, log_dock})
    view->addAction(d->toggleViewAction());
  menus_ = {file, bench_menu, view};

  state_label_ = new QLabel("noise off", this);
  message_label_ = new QLabel(this);
  message_label_->setObjectName("benchMessage");
  statusBar()->addWidget(state_label_);
  statusBar()->addWidget(message_label_, 1);

  connect(setup_, &BenchSetupPanel::averagingInvalidated, this,
          &CharacterizeWorkspace::restartForNewSetup);
  timer_.setParent(this);  // in the object tree: `metrack-studio --stats` counts it
  connect(&timer_, &QTimer::timeout, this, &CharacterizeWorkspace::tick);
  timer_.start(100);

  QSettings settings;
  restoreState(settings.value("characterize/state").toByteArray());
  record_folder_ =
      settings
          .value("characterize/folder",
                 QDir(QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation))
                     .filePath("metrack-characterization"))
          .toString();
  const QString rig = settings.value("characterize/rig").toString();
  if (!rig.isEmpty() && QFileInfo(rig).isFile()) openRig(rig);
  updateActions();
}

CharacterizeWorkspace::~CharacterizeWorkspace() {
  jobs_.cancel();
  bench_.stop();
  bench_.close_recording("studio closed");
}

QDockWidget* CharacterizeWorkspace::addDock(const QString& title, const QString& name, QWidget* w,
                                            Qt::DockWidgetArea area) {
  auto* d = new QDockWidget(title, this);
  d->setObjectName(name);
  d->setWidget(w);
  addDockWidget(area, d);
  return d;
}

QDockWidget* CharacterizeWorkspace::dock(const QString& object_name) const {
  return findChild<QDockWidget*>(object_name);
}

bool CharacterizeWorkspace::openRig(const QString& path) {
  try {
    rig_ = io::read_rig_file(path.toStdString());
    rig_path_ = path;
    QStringList names;
    for (const auto& node : rig_->sensors)
      for (const auto& e : node.elements)
        names << QString::fromStdString(node.name) + "-" + QChar(e.axis).toUpper();
    setup_->setElementNames(names);
    log("rig " + path + ": " + QString::number(names.size()) + " elements");
    refreshTable();
    return true;
  } catch (const std::exception& e) {
    message(QString::fromUtf8(e.what()), true);
    return false;
  }
}

bool CharacterizeWorkspace::compareWithSession(const QString& path) {
  try {
    const io::EarlierCharacterization e = io::read_earlier_characterization(path.toStdString());
    const QString element = QString::fromStdString(e.element);
    earlier_[element] = e.values;
    log(QString("%1 is compared with %2 (%3): fc %4 Hz, S %5 kV/T")
            .arg(element, path, QString::fromStdString(e.start_utc))
            .arg(e.values.center_frequency_hz, 0, 'f', 2)
            .arg(e.values.sensitivity_v_per_t / 1e3, 0, 'f', 2));
    refreshTable();
    return true;
  } catch (const std::exception& e) {
    message(QString::fromUtf8(e.what()), true);
    return false;
  }
}

std::optional<Element> CharacterizeWorkspace::previousElement(const QString& name) const {
  if (const auto it = earlier_.find(name); it != earlier_.end()) return it->second;
  if (!rig_) return std::nullopt;
  try {
    const auto [s, i] = io::find_element(*rig_, name.toStdString(), rig_path_.toStdString());
    return rig_->sensors[static_cast<std::size_t>(s)].elements[static_cast<std::size_t>(i)];
  } catch (const Error&) {
    return std::nullopt;  // a new sensor: nothing to compare with
  }
}

CharacterizeWorkspace::QueueItem& CharacterizeWorkspace::currentItem() {
  const QString element = setup_->element();
  if (current_ >= 0 && queue_[static_cast<std::size_t>(current_)].element == element &&
      queue_[static_cast<std::size_t>(current_)].state != QueueItem::State::kFitted)
    return queue_[static_cast<std::size_t>(current_)];
  for (std::size_t k = 0; k < queue_.size(); ++k)
    if (queue_[k].element == element && queue_[k].state == QueueItem::State::kPending) {
      current_ = static_cast<int>(k);
      return queue_[k];
    }
  QueueItem item;
  item.element = element;
  queue_.push_back(item);
  current_ = static_cast<int>(queue_.size()) - 1;
  return queue_.back();
}

bool CharacterizeWorkspace::start() {
  if (bench_.running() || jobs_.busy()) return false;
  const io::BenchSourceOptions source = setup_->sourceOptions();
  const io::BenchSetup setup = setup_->setup();
  // A sweep of one element saved and fitted under another's name would go into
  // the rig as the wrong element.
  if (source.kind == io::BenchSourceKind::kSimulated && setup_->simulatedElement() != "new" &&
      setup_->simulatedElement() != setup_->element()) {
    message("The simulated coil holds " + setup_->simulatedElement() + " but the element is " +
                setup_->element() + ": choose one element",
            true);
    return false;
  }
  try {
    bench_.open(source, setup);
    if (bench_.setup().element != setup.element) {
      // A replayed characterization session brings the setup it was recorded with.
      setup_->setElement(QString::fromStdString(bench_.setup().element));
      log(QString("replaying a characterization session: its setup is used (element %1, "
                  "reference %2 V/T)")
              .arg(QString::fromStdString(bench_.setup().element))
              .arg(bench_.setup().reference_sensitivity_v_per_t));
    }
    QString path;
    if (record_sessions_) {
      QDir().mkpath(record_folder_);
      QString name = QString::fromStdString(bench_.setup().element);
      name.replace(QRegularExpression("[^A-Za-z0-9_.-]"), "_");
      path = QDir(record_folder_)
                 .filePath(name + "-" +
                           QDateTime::currentDateTimeUtc().toString("yyyyMMdd-HHmmss") + ".h5");
    }
    bench_.start(path.toStdString());
    QueueItem& item = currentItem();
    item.state = QueueItem::State::kMeasuring;
    item.session_path = path;
    item.report.reset();
    item.message.clear();
    log(QString("noise on: %1, %2 in the coil, %3 V rms%4")
            .arg(QString::fromStdString(bench_.source_label()), item.element)
            .arg(bench_.setup().noise_rms_v)
            .arg(path.isEmpty() ? QString() : ", recording " + path));
    message({});
  } catch (const std::exception& e) {
    message(QString::fromUtf8(e.what()), true);
    return false;
  }
  drawn_generation_ = 0;
  status_.reset();  // the previous measurement's status is not this one's
  refreshTable();
  updateActions();
  return true;
}

void CharacterizeWorkspace::restartForNewSetup() {
  if (!bench_.running()) return;
  // The noise, the coil or the scaling changed: the averages so far describe
  // another measurement. Start again (the session so far is closed as such).
  bench_.stop();
  const std::string closed = bench_.close_recording("setup changed");
  if (!closed.empty()) log("closed " + QString::fromStdString(closed) + " (setup changed)");
  log("setup changed: the averages start again");
  start();
}

void CharacterizeWorkspace::resetAverages() {
  if (!bench_.running()) return;
  bench_.reset_averages();
  log("averages reset");
}

void CharacterizeWorkspace::stopAcquisition() {
  if (!bench_.running()) return;
  bench_.stop();
  const std::string closed = bench_.close_recording("stopped before a fit");
  if (current_ >= 0) queue_[static_cast<std::size_t>(current_)].state = QueueItem::State::kPending;
  log("noise off" + (closed.empty() ? QString() : ", closed " + QString::fromStdString(closed)));
  refreshTable();
  updateActions();
}

bool CharacterizeWorkspace::awaitingFit() const {
  // Averaging, or a replay that ended by itself with its averages unfitted.
  return bench_.running() || (current_ >= 0 && queue_[static_cast<std::size_t>(current_)].state ==
                                                   QueueItem::State::kMeasuring);
}

bool CharacterizeWorkspace::stopAndFit() {
  if (!awaitingFit() || jobs_.busy()) return false;
  const characterization::CharacterizationSnapshot snapshot = bench_.stop();
  QueueItem& item = currentItem();
  item.state = QueueItem::State::kFitting;
  log(QString("noise off after %1 s; fitting %2")
          .arg(snapshot.frames / 48000.0, 0, 'f', 1)
          .arg(item.element));
  const characterization::CharacterizerConfig config = characterizer_config(bench_.setup());
  const std::string element = item.element.toStdString();
  const std::optional<Element> previous = previousElement(item.element);
  const std::string origin =
      item.session_path.isEmpty() ? bench_.source_label() : item.session_path.toStdString();
  job_result_ = std::make_shared<std::optional<io::CharacterizeReport>>();
  auto out = job_result_;
  jobs_.start("fit " + element,
              [snapshot, config, element, previous, origin, out](const io::JobContext&) {
                io::CharacterizeReport r;
                r.result = characterization::characterize(snapshot, config);
                r.carriers_hz = config.carriers_hz;
                r.element = element;
                r.origin = origin;
                r.quality = characterization::assess_fit(r.result.fit, previous, element);
                *out = std::move(r);
              });
  refreshTable();
  updateActions();
  return true;
}

void CharacterizeWorkspace::onFitDone(const io::JobOutcome& outcome) {
  if (current_ < 0) return;
  QueueItem& item = queue_[static_cast<std::size_t>(current_)];
  if (outcome.ok && job_result_ && job_result_->has_value()) {
    const io::CharacterizeReport& r = **job_result_;
    item.report = r;
    item.state = QueueItem::State::kFitted;
    item.message = r.quality.passed()
                       ? QString()
                       : "gates: " + QString::fromStdString(r.quality.problems.front());
    try {
      const std::string path =
          bench_.finish(r.result.transfer, io::characterization_to_json(r).dump(2));
      if (!path.empty()) log("wrote " + QString::fromStdString(path));
    } catch (const std::exception& e) {
      message(QString("the session could not be completed: ") + e.what(), true);
    }
    last_fit_ = r;
    showFit(r);
    log(QString("%1: fc %2 Hz, fb %3 Hz, G %4 dB, S %5 kV/T, error %6 dB%7")
            .arg(item.element)
            .arg(r.result.fit.response.center_frequency_hz, 0, 'f', 2)
            .arg(r.result.fit.response.bandwidth_hz, 0, 'f', 2)
            .arg(r.result.fit.response.gain_db, 0, 'f', 1)
            .arg(r.result.fit.sensitivity_v_per_t / 1e3, 0, 'f', 2)
            .arg(r.result.fit.refined.error_db, 0, 'f', 3)
            .arg(r.quality.passed() ? QString(", passes the gates") : ", " + item.message));
    // The fit's warnings, as `metrack characterize` prints them ("warning: ...").
    for (const std::string& w : r.result.fit.warnings)
      log(item.element + ": warning: " + QString::fromStdString(w));
    message(r.quality.passed() ? item.element + " fitted" : item.element + ": " + item.message,
            !r.quality.passed());
  } else {
    item.state = QueueItem::State::kFailed;
    item.message =
        outcome.cancelled ? QString("fit cancelled") : QString::fromStdString(outcome.error);
    bench_.close_recording(outcome.cancelled ? "fit cancelled" : "fit failed: " + outcome.error);
    message(item.element + ": " + item.message, true);  // a message, never a fit
  }
  // The next pending element of the queue goes into the coil.
  for (const QueueItem& q : queue_)
    if (q.state == QueueItem::State::kPending) {
      setup_->setElement(q.element);
      log("next: place " + q.element + " in the coil, then Start noise");
      break;
    }
  refreshTable();
  updateActions();
}

void CharacterizeWorkspace::queueElements(const QStringList& elements) {
  for (const QString& e : elements) {
    QueueItem item;
    item.element = e;
    queue_.push_back(item);
  }
  if (!bench_.running() && !jobs_.busy()) {
    for (const QueueItem& q : queue_)
      if (q.state == QueueItem::State::kPending) {
        setup_->setElement(q.element);
        break;
      }
  }
  log("queued " + elements.join(", "));
  refreshTable();
}

bool CharacterizeWorkspace::writeIntoRig(const QString& out_path, bool include_failed_gates) {
  if (!rig_) {
    message("no rig opened to write into (File > Open rig…)", true);
    return false;
  }
  std::vector<io::ElementUpdate> updates;
  std::vector<std::size_t> rows;
  for (std::size_t k = 0; k < queue_.size(); ++k) {
    const QueueItem& q = queue_[k];
    if (q.state != QueueItem::State::kFitted || !q.report) continue;
    if (!q.report->quality.passed() && !include_failed_gates) continue;
    try {
      (void)io::find_element(*rig_, q.element.toStdString(), rig_path_.toStdString());
    } catch (const Error&) {
      continue;  // not an element of this rig (a new sensor)
    }
    // A later measurement of the same element replaces an earlier one.
    for (std::size_t u = 0; u < updates.size(); ++u)
      if (updates[u].element == q.element.toStdString()) {
        updates.erase(updates.begin() + static_cast<long>(u));
        rows.erase(rows.begin() + static_cast<long>(u));
        break;
      }
    io::ElementUpdate u = io::element_update(q.element.toStdString(), q.report->result.fit);
    u.session_path = q.session_path.toStdString();
    updates.push_back(u);
    rows.push_back(k);
  }
  if (updates.empty()) {
    message("nothing to write: no fitted element of this rig passes the quality gates", true);
    return false;
  }
  try {
    const io::RigUpdateReport r = io::write_elements_into_rig(
        rig_path_.toStdString(), updates, out_path.toStdString(), !out_path.isEmpty(),
        "the new rig");
    for (const std::size_t k : rows) queue_[k].written = true;
    log(QString("wrote %1 element(s) into %2%3")
            .arg(updates.size())
            .arg(QString::fromStdString(r.rig_written))
            .arg(r.rig_backup.empty()
                     ? QString()
                     : "; the previous rig is kept as " + QString::fromStdString(r.rig_backup)));
    message("rig written: " + QString::fromStdString(r.rig_written));
    if (out_path.isEmpty()) openRig(rig_path_);  // the new values are the reference now
    refreshTable();
    return true;
  } catch (const std::exception& e) {
    message(QString::fromUtf8(e.what()), true);
    return false;
  }
}

void CharacterizeWorkspace::tick() {
  const io::BenchEvent ev = bench_.poll();
  if (ev.kind != io::BenchEvent::Kind::kNone) {
    if (ev.kind == io::BenchEvent::Kind::kEnded) {
      log(QString::fromStdString(ev.message) +
          ": the noise is off; Stop & fit fits what was averaged");
      message("the replay ended: fit it with Stop & fit");
    } else {
      bench_.close_recording(ev.kind == io::BenchEvent::Kind::kClipped ? "clipped" : ev.message);
      if (current_ >= 0)
        queue_[static_cast<std::size_t>(current_)].state = QueueItem::State::kPending;
      message(QString::fromStdString(ev.message), true);
      log(QString::fromStdString(ev.message));
    }
    updateActions();
    refreshTable();
  }
  // The snapshot is copied only when the bench published a new one (~3 Hz),
  // not on every 100 ms tick.
  if (bench_.generation() != drawn_generation_) {
    status_ = bench_.status();
    drawn_generation_ = status_->generation;
    redrawLive(*status_);
  }
  if (!jobs_.running()) {
    if (auto outcome = jobs_.take_outcome()) onFitDone(*outcome);
  }
}

void CharacterizeWorkspace::redrawLive(const io::BenchStatus& s) {
  state_label_->setText(s.running ? QString("noise on · %1 · %2 s averaged")
                                        .arg(QString::fromStdString(s.source_label))
                                        .arg(s.seconds, 0, 'f', 1)
                                  : QString("noise off"));
  if (!s.snapshot || !s.progress) {
    readiness_->setValue(0);
    readiness_->setFormat(s.running ? "averaging: waiting for the first segment"
                                    : "averaging: no data");
    averages_label_->clear();
    return;
  }
  const auto& p = *s.progress;
  const double eps = p.worst_error;
  readiness_->setValue(eps <= 0.05 ? 100 : static_cast<int>(100.0 * 0.05 / eps));
  readiness_->setFormat(
      QString("ε %1 %  (%2)").arg(100.0 * eps, 0, 'f', 2).arg(p.ready ? "ready" : "averaging"));
  readiness_->setStyleSheet(p.ready ? "QProgressBar::chunk { background: #2e9d44; }" : "");
  averages_label_->setText(QString("  n = %1 · at %2 Hz: γ² %3, ε %4 %%5")
                               .arg(p.averages)
                               .arg(p.resonance_hz, 0, 'f', 1)
                               .arg(p.coherence_at_resonance, 0, 'f', 4)
                               .arg(100.0 * p.error_at_resonance, 0, 'f', 2)
                               .arg(s.dropped_frames > 0
                                        ? QString(" · %1 frames LOST").arg(s.dropped_frames)
                                        : QString()));
  const auto asd =
      characterization::transfer_curves(s.snapshot->transfer, kAsdLow_hz, kAsdHigh_hz, 3000,
                                        bench_.setup().reference_sensitivity_v_per_t);
  asd_plot_->setCurveData(asd_me_, asd.frequency_hz, asd.me_asd_v_per_rthz);
  asd_plot_->setCurveData(asd_ref_, asd.frequency_hz, asd.reference_asd_v_per_rthz);
  const auto h =
      characterization::transfer_curves(s.snapshot->transfer, kTransferLow_hz, kTransferHigh_hz);
  magnitude_plot_->setCurveData(mag_, h.frequency_hz, h.magnitude_db);
  phase_plot_->setCurveData(phase_, h.frequency_hz, h.phase_deg);
  coherence_plot_->setCurveData(coh_, h.frequency_hz, h.coherence);
  const std::optional<Element> previous = previousElement(setup_->element());
  magnitude_plot_->setCurveVisible(mag_prev_, previous.has_value());
  if (previous)
    magnitude_plot_->setCurveData(
        mag_prev_, h.frequency_hz,
        characterization::element_level_db(*previous, 48000.0, h.frequency_hz));
  for (PlotWidget* plot : {asd_plot_, magnitude_plot_, phase_plot_, coherence_plot_})
    plot->refresh();
}

void CharacterizeWorkspace::showFit(const io::CharacterizeReport& r) {
  const characterization::SensorFit& f = r.result.fit;
  const auto& x = f.measured.frequency_hz;
  fit_plot_->setCurveData(fit_measured_, x, f.measured.level_db);
  fit_plot_->setCurveData(fit_bandpass_, x, f.bandpass_db);
  fit_plot_->setCurveData(fit_sweep_, x, f.sweep_db);
  fit_plot_->setCurveData(fit_refined_, x, f.refined_db);
  const std::optional<Element> previous = previousElement(QString::fromStdString(r.element));
  fit_plot_->setCurveVisible(fit_prev_, previous.has_value());
  if (previous) {
    // Relative to the new fit's peak, as the other curves.
    fit_plot_->setCurveData(
        fit_prev_, x,
        characterization::element_level_db(*previous, 48000.0, x, f.sensitivity_v_per_t));
  }
  fit_plot_->setCurveName(fit_bandpass_,
                          QString("band-pass fit (%1 dB)").arg(f.bandpass.error_db, 0, 'f', 2));
  fit_plot_->setCurveName(fit_sweep_,
                          QString("sweep fit (%1 dB)").arg(f.sweep.error_db, 0, 'f', 2));
  fit_plot_->setCurveName(fit_refined_,
                          QString("refined (%1 dB)").arg(f.refined.error_db, 0, 'f', 2));
  residual_plot_->setCurveData(residual_, x, characterization::fit_residual_db(f));
  fit_plot_->refresh();
  residual_plot_->refresh();
}

void CharacterizeWorkspace::refreshTable() {
  table_->setRowCount(static_cast<int>(queue_.size()));
  for (std::size_t k = 0; k < queue_.size(); ++k) {
    const QueueItem& q = queue_[k];
    const int row = static_cast<int>(k);
    QStringList cells(12);
    cells[0] = q.element;
    cells[1] = state_name(q.state) + (q.written ? ", in rig" : "");
    if (q.report) {
      const auto& f = q.report->result.fit;
      cells[2] = QString::number(f.response.center_frequency_hz, 'f', 2);
      cells[3] = QString::number(f.response.bandwidth_hz, 'f', 2);
      cells[4] = QString::number(f.response.gain_db, 'f', 1);
      cells[5] = QString::number(f.sensitivity_v_per_t / 1e3, 'f', 2);
      if (const auto prev = previousElement(q.element))
        if (const auto c = characterization::element_change(*prev, f.response.center_frequency_hz,
                                                            f.sensitivity_v_per_t)) {
          cells[6] = QString::asprintf("%+.2f", c->fc_shift_hz);
          cells[7] = QString::asprintf("%+.1f", 100.0 * (c->sensitivity_ratio - 1.0));
        }
      cells[8] = QString::asprintf("%.2f → %.3f", f.bandpass.error_db, f.refined.error_db);
      cells[9] = QString::number(
          characterization::averaging_progress(q.report->result.transfer).coherence_at_resonance,
          'f', 4);
      QStringList phases;
      for (const double p : f.carrier_phase_rad)
        phases << QString::number(p * 180.0 / M_PI, 'f', 1);
      cells[10] = phases.join(" ");
    }
    cells[11] = q.message.isEmpty() ? QFileInfo(q.session_path).fileName() : q.message;
    for (int c = 0; c < 12; ++c) {
      auto* item = new QTableWidgetItem(cells[c]);
      if (c == 11 && !q.message.isEmpty()) item->setForeground(QColor("#b00020"));
      if (c == 11) item->setToolTip(q.session_path);
      table_->setItem(row, c, item);
    }
  }
  table_->resizeColumnsToContents();
}

void CharacterizeWorkspace::updateActions() {
  const bool running = bench_.running();
  const bool busy = jobs_.busy();
  start_action_->setEnabled(!running && !busy);
  fit_action_->setEnabled(awaitingFit() && !busy);
  reset_action_->setEnabled(running);
  bool fitted = false;
  for (const QueueItem& q : queue_) fitted |= q.state == QueueItem::State::kFitted;
  write_action_->setEnabled(fitted && !busy);
  setup_->setLocked(running || busy);
  state_label_->setText(running ? "noise on" : busy ? "fitting…" : "noise off");
}

void CharacterizeWorkspace::message(const QString& text, bool error) {
  message_ = text;
  message_label_->setText(text);
  message_label_->setStyleSheet(error ? "QLabel { color: #b00020; font-weight: bold; }" : "");
  if (error && !text.isEmpty()) log("error: " + text);
}

void CharacterizeWorkspace::log(const QString& line) {
  log_->appendPlainText(QDateTime::currentDateTime().toString("HH:mm:ss  ") + line);
}

bool CharacterizeWorkspace::ask(const QString& title, const QString& text) {
  if (ask_) return ask_(title, text);
  return QMessageBox::question(this, title, text, QMessageBox::Yes | QMessageBox::No,
                               QMessageBox::No) == QMessageBox::Yes;
}

void CharacterizeWorkspace::closeEvent(QCloseEvent* event) {
  if (bench_.running() && record_sessions_ &&
      !ask("Characterization", "The noise is on and a session is recording. Stop and close it?")) {
    event->ignore();
    return;
  }
  jobs_.cancel();
  stopAcquisition();
  QSettings settings;
  settings.setValue("characterize/state", saveState());
  settings.setValue("characterize/folder", record_folder_);
  settings.setValue("characterize/rig", rig_path_);
  event->accept();
}

}  // namespace metrack::ui
