#include "ui/calibrate/calibrate_workspace.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QRadioButton>
#include <QSpinBox>
#include <QSplitter>
#include <QStatusBar>
#include <QTableWidget>
#include <QThread>
#include <QVBoxLayout>
#include <QWizard>

#include "core/error.h"
#include "io/distances_tsv.h"
#include "io/rig_json.h"
#include "ui/calibrate/gated_page.h"
#include "ui/calibrate/wizard_widgets.h"
#include "ui/plots/plot_widget.h"

namespace metrack::ui {

namespace {

using wizard::cell;
using wizard::cm;
using wizard::make_table;
using wizard::message_label;
using wizard::show_message;

QTableWidgetItem* number_cell(const QString& text) {
  return cell(text, true);
}

QString state_text(CalibrateWorkspace::Entry::State s) {
  using S = CalibrateWorkspace::Entry::State;
  switch (s) {
    case S::kRecording:
      return "recording";
    case S::kNeedsReference:
      return "needs its reference";
    case S::kQueued:
      return "queued";
    case S::kLoading:
      return "loading";
    case S::kLoaded:
      return "loaded";
    case S::kFailed:
      return "refused";
  }
  return {};
}

// A coverage histogram as steps centred on each bin, closed at both ends.
void histogram_curve(const calibration::PairCoverage& c, std::vector<double>& x,
                     std::vector<double>& y) {
  const double bin_cm = 100.0 * c.limits().bin_m;
  x.assign(1, 100.0 * c.bin_low_m(0) - bin_cm / 2);
  y.assign(1, 0.0);
  for (std::size_t b = 0; b < c.histogram().size(); ++b) {
    x.push_back(100.0 * c.bin_low_m(b) + bin_cm / 2);
    y.push_back(static_cast<double>(c.histogram()[b]));
  }
  x.push_back(100.0 * c.bin_low_m(c.histogram().size()) + bin_cm / 2);
  y.push_back(0.0);
}

}  // namespace

CalibrateWorkspace::CalibrateWorkspace(QWidget* parent) : QMainWindow(parent) {
  setObjectName("CalibrateWorkspace");
  setWindowTitle("Calibrate");
  folder_ = QDir::home().filePath("metrack-calibration/" +
                                  QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss"));

  wizard_ = new QWizard(this);
  wizard_->setObjectName("calibrationWizard");
  wizard_->setWindowFlags(Qt::Widget);
  wizard_->setWizardStyle(QWizard::ClassicStyle);
  wizard_->setOption(QWizard::NoCancelButton, true);
  wizard_->setOption(QWizard::NoBackButtonOnStartPage, true);
  wizard_->setButtonText(QWizard::FinishButton, "New calibration");
  const std::vector<QWizardPage*> pages = {buildRigPage(),   buildCollectPage(), buildAlignPage(),
                                           buildTrainPage(), buildResultsPage(), buildSavePage()};
  for (int i = 0; i < static_cast<int>(pages.size()); ++i) {
    wizard_->setPage(i, pages[static_cast<std::size_t>(i)]);
    pages_.push_back(static_cast<GatedPage*>(pages[static_cast<std::size_t>(i)]));
  }
  // Finish starts over with the same rig and recordings (another method,
  // other recordings); a QWizard embedded as a widget must not close.
  connect(wizard_, &QWizard::finished, this, [this](int) {
    wizard_->show();
    wizard_->restart();
  });
  setCentralWidget(wizard_);

  auto* file = menuBar()->addMenu("&File");
  file->addAction("Add session…", this, [this] {
    const QString path =
        QFileDialog::getOpenFileName(this, "Add a session", folder_, "metrack sessions (*.h5)");
    if (!path.isEmpty()) addRecording(path, role_->currentIndex() == 1);
  });
  file->addAction("Add audio and reference…", this, [this] {
    const QString audio = QFileDialog::getOpenFileName(this, "Audio of the recording", folder_,
                                                       "Audio (*.wav *.w64 *.rf64 *.caf *.flac)");
    if (audio.isEmpty()) return;
    const QString ref = QFileDialog::getOpenFileName(this, "Its optical reference",
                                                     QFileInfo(audio).path(), "Reference (*.tsv)");
    if (ref.isEmpty()) return;
    // The rig that recorded it: a rig.json beside the audio (as `metrack
    // simulate` writes), else the wizard's rig file.
    QString rig = QFileInfo(audio).dir().filePath("rig.json");
    if (!QFileInfo::exists(rig)) rig = file_radio_->isChecked() ? rig_path_->text() : QString();
    addRecording((rig.isEmpty() ? QString() : rig + ":") + audio + ":" + ref,
                 role_->currentIndex() == 1);
  });
  auto* wizard_menu = menuBar()->addMenu("&Calibration");
  wizard_menu->addAction("Start over", this, [this] { wizard_->restart(); });
  menus_ = {file, wizard_menu};

  statusBar()->showMessage("Calibrate the rig against the optical reference (paper 2.3)");
  timer_.setParent(this);  // in the object tree: `metrack-studio --stats` counts it
  connect(&timer_, &QTimer::timeout, this, &CalibrateWorkspace::tick);
  timer_.start(100);
  useSimulatedRig();
}

CalibrateWorkspace::~CalibrateWorkspace() {
  jobs_.cancel();
  acquisition_.stop();
}

void CalibrateWorkspace::stopAcquisition() {
  if (acquisition_.recording()) stopRecording();
  acquisition_.stop();
  tick();
}

void CalibrateWorkspace::closeEvent(QCloseEvent* event) {
  stopAcquisition();
  jobs_.cancel();
  QMainWindow::closeEvent(event);
}

bool CalibrateWorkspace::busy() const {
  return acquisition_.recording() || jobs_.busy() || !load_queue_.empty();
}

void CalibrateWorkspace::message(const QString& text, bool error) {
  message_ = text;
  statusBar()->showMessage(text);
  const int page = wizard_->currentId();
  QLabel* label = page == kRigPage       ? rig_message_
                  : page == kCollectPage ? collect_message_
                  : page == kAlignPage   ? align_message_
                  : page == kTrainPage   ? train_message_
                  : page == kResultsPage ? results_message_
                                         : save_message_;
  if (label) show_message(label, text, error);
}

bool CalibrateWorkspace::ask(const QString& title, const QString& text) {
  if (ask_) return ask_(title, text);
  return QMessageBox::question(this, title, text) == QMessageBox::Yes;
}

// ---- page 1: rig and reference ------------------------------------------

QWizardPage* CalibrateWorkspace::buildRigPage() {
  auto* page = new GatedPage(this);
  page->setTitle("1  Rig and reference");
  page->setSubTitle(
      "The rig to calibrate, and where the reference distances come from: the simulated rig's "
      "own truth, or the optical motion-capture system's reference files (one per recording).");
  auto* layout = new QVBoxLayout(page);
  sim_radio_ = new QRadioButton("Simulated rig — the simulator's truth is the reference", page);
  file_radio_ = new QRadioButton(
      "Rig file — an audio interface records; optical reference files (reference TSV) are "
      "imported after each recording",
      page);
  sim_radio_->setChecked(true);
  auto* sim_box = new QGroupBox("Simulated rig", page);
  auto* sim_form = new QFormLayout(sim_box);
  imperfections_ = new QComboBox(sim_box);
  imperfections_->addItems({"default", "noise-only", "none"});
  imperfections_->setToolTip(
      "default: the hardware imperfections the calibration corrects; noise-only: ideal "
      "hardware with sensor noise; none: ideal");
  rig_seed_ = new QSpinBox(sim_box);
  rig_seed_->setRange(1, 1000000);
  fast_ = new QCheckBox("Faster than real time", sim_box);
  fast_->setToolTip(
      "The simulated rig runs as fast as the engine takes it (a 20 s recording in "
      "about a second)");
  sim_form->addRow("Hardware", imperfections_);
  sim_form->addRow("Rig seed", rig_seed_);
  sim_form->addRow("", fast_);
  auto* file_box = new QGroupBox("Rig file", page);
  auto* file_form = new QFormLayout(file_box);
  auto* rig_row = new QHBoxLayout;
  rig_path_ = new QLineEdit(file_box);
  rig_path_->setPlaceholderText("rig.json");
  auto* browse = new QPushButton("Browse…", file_box);
  rig_row->addWidget(rig_path_, 1);
  rig_row->addWidget(browse);
  device_ = new QLineEdit(file_box);
  device_->setPlaceholderText("audio interface (part of its name; empty = none, files only)");
  file_form->addRow("Rig", rig_row);
  file_form->addRow("Record from", device_);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString p = QFileDialog::getOpenFileName(this, "Rig", {}, "rig (*.json)");
    if (!p.isEmpty()) rig_path_->setText(p);
  });
  auto* folder_box = new QGroupBox("Recordings folder", page);
  auto* folder_row = new QHBoxLayout(folder_box);
  folder_edit_ = new QLineEdit(folder_, folder_box);
  folder_edit_->setToolTip(
      "Sessions recorded in the wizard, and by default the calibration and "
      "its calibration set, go here (never over an existing file)");
  folder_row->addWidget(folder_edit_);
  rig_message_ = message_label(page);
  layout->addWidget(sim_radio_);
  layout->addWidget(sim_box);
  layout->addWidget(file_radio_);
  layout->addWidget(file_box);
  layout->addWidget(folder_box);
  layout->addStretch(1);
  layout->addWidget(rig_message_);
  const auto update = [this, sim_box, file_box] {
    sim_box->setEnabled(sim_radio_->isChecked());
    file_box->setEnabled(file_radio_->isChecked());
  };
  connect(sim_radio_, &QRadioButton::toggled, this, update);
  update();
  page->setValidate([this] { return applyRigPage(); });
  return page;
}

bool CalibrateWorkspace::applyRigPage() {
  setRecordFolder(folder_edit_->text().trimmed());
  if (sim_radio_->isChecked())
    return useSimulatedRig(imperfections_->currentText(), rig_seed_->value(), fast_->isChecked());
  return useRigFile(rig_path_->text().trimmed(), device_->text().trimmed());
}

void CalibrateWorkspace::setRecordFolder(const QString& folder) {
  if (folder.isEmpty()) return;
  folder_ = folder;
  if (folder_edit_) folder_edit_->setText(folder);
}

bool CalibrateWorkspace::useSimulatedRig(const QString& imperfections, int rig_seed, bool fast) {
  if (acquisition_.recording()) {
    message("a recording is in progress", true);
    return false;
  }
  io::SourceOptions o;
  o.kind = io::SourceKind::kSimulated;
  o.simulation.imperfections = imperfections.toStdString();
  o.simulation.rig_seed = static_cast<std::uint64_t>(rig_seed);
  o.simulation.duration_s = 24 * 3600.0;
  o.fast = fast;
  try {
    acquisition_.open(o, "");
  } catch (const std::exception& e) {
    message(QString("The simulated rig cannot start: %1").arg(e.what()), true);
    return false;
  }
  const std::string fingerprint = rig_fingerprint(acquisition_.source().rig);
  if (rig_ && rig_fingerprint(*rig_) != fingerprint && !entries_.empty())
    message("Another rig: recordings of the previous one will be refused", true);
  rig_ = acquisition_.source().rig;
  source_options_ = o;
  simulated_ = true;
  has_live_source_ = true;
  if (sim_radio_) {
    sim_radio_->setChecked(true);
    imperfections_->setCurrentText(imperfections);
    rig_seed_->setValue(rig_seed);
    fast_->setChecked(fast);
  }
  refreshAll();
  return true;
}

bool CalibrateWorkspace::useRigFile(const QString& path, const QString& audio_device) {
  if (acquisition_.recording()) {
    message("a recording is in progress", true);
    return false;
  }
  if (path.isEmpty()) {
    message("Choose the rig file (rig.json) of the rig to calibrate", true);
    return false;
  }
  try {
    rig_ = io::read_rig_file(path.toStdString());
  } catch (const std::exception& e) {
    message(e.what(), true);
    return false;
  }
  acquisition_.stop();
  simulated_ = false;
  has_live_source_ = !audio_device.isEmpty();
  source_options_ = {};
  source_options_.kind = io::SourceKind::kAudioInterface;
  source_options_.device_name = audio_device.toStdString();
  source_options_.rig_path = path.toStdString();
  if (file_radio_) {
    file_radio_->setChecked(true);
    rig_path_->setText(path);
    device_->setText(audio_device);
  }
  refreshAll();
  return true;
}

// ---- page 2: collect ----------------------------------------------------

QWizardPage* CalibrateWorkspace::buildCollectPage() {
  auto* page = new GatedPage(this);
  page->setTitle("2  Collect training and validation recordings");
  page->setSubTitle(
      "Record now (scenario A: move the wand for one pair through 10–60 cm; scenario B: gait), "
      "or add sessions and audio + reference files. Every pair needs at least 27 samples in "
      "range; a narrow range trains a calibration that extrapolates badly.");
  auto* layout = new QVBoxLayout(page);
  auto* record_box = new QGroupBox("Record now", page);
  auto* rec_row = new QHBoxLayout(record_box);
  motion_ = new QComboBox(record_box);
  motion_->addItems({"Gait (scenario B)", "Wand for one pair (scenario A)"});
  wand_pair_ = new QComboBox(record_box);
  role_ = new QComboBox(record_box);
  role_->addItems({"training", "validation"});
  duration_ = new QDoubleSpinBox(record_box);
  duration_->setRange(2.0, 3600.0);
  duration_->setValue(20.0);
  duration_->setSuffix(" s");
  record_button_ = new QPushButton("Record", record_box);
  record_button_->setObjectName("calibrationRecord");
  rec_row->addWidget(motion_);
  rec_row->addWidget(new QLabel("pair", record_box));
  rec_row->addWidget(wand_pair_);
  rec_row->addWidget(new QLabel("as", record_box));
  rec_row->addWidget(role_);
  rec_row->addWidget(duration_);
  rec_row->addWidget(record_button_);
  live_label_ = new QLabel(record_box);
  rec_row->addWidget(live_label_, 1);
  connect(record_button_, &QPushButton::clicked, this, [this] {
    if (acquisition_.recording()) {
      stopRecording();
      return;
    }
    const bool wand = motion_->currentIndex() == 1;
    recordNow(wand ? "wand" : "gait", role_->currentIndex() == 1, duration_->value(),
              wand_pair_->currentText());
  });
  connect(motion_, &QComboBox::currentIndexChanged, this,
          [this](int i) { wand_pair_->setEnabled(i == 1); });
  wand_pair_->setEnabled(false);

  auto* split = new QSplitter(Qt::Vertical, page);
  auto* top = new QWidget(split);
  auto* top_layout = new QVBoxLayout(top);
  top_layout->setContentsMargins(0, 0, 0, 0);
  entry_table_ = make_table({"recording", "role", "motion", "duration", "state"}, top);
  entry_table_->setObjectName("calibrationRecordings");
  auto* buttons = new QHBoxLayout;
  auto* add_session = new QPushButton("Add session…", top);
  auto* add_audio = new QPushButton("Add audio + reference…", top);
  auto* import_ref = new QPushButton("Import reference…", top);
  auto* toggle = new QPushButton("Training ⇄ validation", top);
  auto* remove = new QPushButton("Remove", top);
  for (auto* b : {add_session, add_audio, import_ref, toggle, remove}) buttons->addWidget(b);
  buttons->addStretch(1);
  load_progress_ = new QProgressBar(top);
  load_progress_->setRange(0, 100);
  load_progress_->setMaximumWidth(200);
  load_progress_->setFormat("loading %p%");
  load_progress_->setVisible(false);
  buttons->addWidget(load_progress_);
  top_layout->addWidget(entry_table_);
  top_layout->addLayout(buttons);
  const auto selected = [this] { return entry_table_->currentRow(); };
  connect(add_session, &QPushButton::clicked, this, [this] { menus_[0]->actions()[0]->trigger(); });
  connect(add_audio, &QPushButton::clicked, this, [this] { menus_[0]->actions()[1]->trigger(); });
  connect(import_ref, &QPushButton::clicked, this, [this, selected] {
    const int row = selected();
    if (row < 0) return;
    const QString ref = QFileDialog::getOpenFileName(this, "The recording's optical reference",
                                                     folder_, "Reference (*.tsv)");
    if (!ref.isEmpty()) importReference(row, ref);
  });
  connect(toggle, &QPushButton::clicked, this, [this, selected] {
    const int row = selected();
    if (row >= 0) setValidation(row, !entries_[static_cast<std::size_t>(row)].validation);
  });
  connect(remove, &QPushButton::clicked, this, [this, selected] {
    const int row = selected();
    if (row >= 0) removeRecording(row);
  });

  auto* bottom = new QWidget(split);
  auto* bottom_layout = new QHBoxLayout(bottom);
  bottom_layout->setContentsMargins(0, 0, 0, 0);
  coverage_table_ = make_table({"pair", "in range", "covered (cm)", "coverage"}, bottom);
  coverage_table_->setObjectName("calibrationCoverage");
  histogram_ = new PlotWidget(bottom);
  histogram_->setXRange(5.0, 65.0);
  histogram_->setYAuto(true, 10.0);
  histogram_->setXLabel("reference distance (cm)");
  histogram_->setYLabel("training samples");
  histogram_curve_ = histogram_->addStaticCurve(QColor(40, 90, 170), "training");
  histogram_->setCurveStyle(histogram_curve_, PlotWidget::CurveStyle::kBars);
  live_histogram_curve_ = histogram_->addStaticCurve(QColor(200, 90, 20), "this recording");
  histogram_->setCurveStyle(live_histogram_curve_, PlotWidget::CurveStyle::kBars);
  histogram_->setLegendVisible(true);
  histogram_->setMinimumHeight(180);
  bottom_layout->addWidget(coverage_table_, 3);
  bottom_layout->addWidget(histogram_, 2);
  connect(coverage_table_, &QTableWidget::currentCellChanged, this, [this] { refreshCollect(); });
  split->addWidget(top);
  split->addWidget(bottom);
  split->setSizes({300, 420});
  collect_message_ = message_label(page);
  layout->addWidget(record_box);
  layout->addWidget(split, 1);
  layout->addWidget(collect_message_);
  page->setComplete([this] { return collectPageComplete(); });
  page->setOnEnter([this] { refreshCollect(); });
  return page;
}

QString CalibrateWorkspace::newSessionPath(const QString& stem) const {
  QDir dir(folder_);
  for (int n = 1;; ++n) {
    const QString name = QString("%1-%2.h5").arg(stem).arg(n, 2, 10, QChar('0'));
    if (!dir.exists(name)) return dir.filePath(name);
  }
}

bool CalibrateWorkspace::recordNow(const QString& motion, bool validation, double seconds,
                                   const QString& pair) {
  if (!rig_) {
    message("Choose the rig first (page 1)", true);
    return false;
  }
  if (acquisition_.recording() || acquisition_.stopping()) {
    message("A recording is in progress", true);
    return false;
  }
  if (!has_live_source_) {
    message("No live source: give the audio interface on page 1, or add recordings from files",
            true);
    return false;
  }
  const bool wand = motion == "wand";
  const auto names = io::pair_names(*rig_);
  if (wand && std::find(names.begin(), names.end(), pair.toStdString()) == names.end()) {
    message(QString("%1 is not a pair of the rig").arg(pair), true);
    return false;
  }
  if (!QDir().mkpath(folder_)) {
    message(QString("%1: cannot create the recordings folder").arg(folder_), true);
    return false;
  }
  io::SourceOptions o = source_options_;
  if (simulated_) {
    o.simulation.scenario = wand ? "wand" : "gait";
    o.simulation.wand_pair = wand ? pair.toStdString() : "A0-S0";
    // A new motion for every recording, the same hardware.
    o.simulation.seed = static_cast<std::uint64_t>(recordings_made_ + 1);
  }
  const QString stem = QString(validation ? "validation" : "training") + "-" +
                       (wand ? "wand-" + pair : QString("gait"));
  io::RecordingRequest request;
  request.path = newSessionPath(stem).toStdString();
  request.duration_s = seconds;
  request.raw = true;  // calibrate re-processes the raw samples
  request.metadata.task = wand ? ("calibration wand " + pair).toStdString() : "calibration gait";
  request.metadata.notes = "recorded by the calibration wizard";
  try {
    acquisition_.open(o, "");
    acquisition_.start_recording(request);
  } catch (const std::exception& e) {
    message(QString("Cannot record: %1").arg(e.what()), true);
    acquisition_.stop();
    return false;
  }
  ++recordings_made_;
  if (motion_) {  // the controls show what is being recorded
    motion_->setCurrentIndex(wand ? 1 : 0);
    if (wand) wand_pair_->setCurrentText(pair);
    role_->setCurrentIndex(validation ? 1 : 0);
    duration_->setValue(seconds);
  }
  Entry e;
  e.spec = QString::fromStdString(request.path);
  e.title = QFileInfo(e.spec).fileName();
  e.motion = wand ? "wand " + pair : "gait";
  e.validation = validation;
  e.state = Entry::State::kRecording;
  entries_.push_back(e);
  recording_entry_ = static_cast<int>(entries_.size()) - 1;
  calibration::CoverageLimits limits;
  live_coverage_.emplace(limits);
  live_pair_ = wand ? pair
                    : (coverage_table_ && coverage_table_->currentRow() >= 0
                           ? coverage_table_->item(coverage_table_->currentRow(), 0)->text()
                           : QString::fromStdString(names.front()));
  report_.reset();
  message(QString("Recording %1 (%2 s)%3")
              .arg(e.title)
              .arg(seconds)
              .arg(wand ? QString(": move the wand of %1 through 10–60 cm").arg(pair) : QString()));
  refreshCollect();
  return true;
}

void CalibrateWorkspace::stopRecording() {
  if (!acquisition_.recording()) return;
  onAcquisitionEvent(
      {io::AcquisitionEvent::Kind::kStopped, "stopped by the user", acquisition_.stop_recording()});
  acquisition_.stop();
}

void CalibrateWorkspace::onAcquisitionEvent(const io::AcquisitionEvent& event) {
  if (!event.recording || recording_entry_ < 0) {
    if (event.kind == io::AcquisitionEvent::Kind::kFailed)
      message(QString("The source failed: %1").arg(QString::fromStdString(event.message)), true);
    refreshCollect();
    return;
  }
  Entry& e = entries_[static_cast<std::size_t>(recording_entry_)];
  const int index = recording_entry_;
  recording_entry_ = -1;
  live_coverage_.reset();
  const io::RecordingSummary& s = *event.recording;
  if (!s.closed_cleanly || s.frames == 0) {
    e.state = Entry::State::kFailed;
    e.message = QString("%1 (%2)").arg(QString::fromStdString(s.end_reason),
                                       QString::fromStdString(s.close_error));
  } else if (simulated_) {
    e.state = Entry::State::kQueued;
    load_queue_.push_back(index);
  } else {
    // Recorded on hardware: the optical reference comes as a file.
    e.state = Entry::State::kNeedsReference;
  }
  message(QString("%1: %2, %3 s")
              .arg(e.title, QString::fromStdString(s.end_reason))
              .arg(s.duration_s, 0, 'f', 1),
          e.state == Entry::State::kFailed);
  acquisition_.stop();
  refreshCollect();
}

void CalibrateWorkspace::addRecording(const QString& spec, bool validation) {
  Entry e;
  e.spec = spec;
  const QStringList parts = spec.split(':');
  e.title = QFileInfo(parts.size() == 3 ? parts[1] : parts[0]).fileName();
  if (parts.size() >= 2) e.title += " + " + QFileInfo(parts.back()).fileName();
  e.motion = "file";
  e.validation = validation;
  e.state = Entry::State::kQueued;
  entries_.push_back(e);
  load_queue_.push_back(static_cast<int>(entries_.size()) - 1);
  report_.reset();
  refreshCollect();
}

bool CalibrateWorkspace::importReference(int index, const QString& reference_path) {
  if (index < 0 || index >= static_cast<int>(entries_.size())) return false;
  Entry& e = entries_[static_cast<std::size_t>(index)];
  if (e.state == Entry::State::kRecording || e.state == Entry::State::kLoading) return false;
  const QString session = e.spec.split(':').front();
  if (!session.endsWith(".h5")) {
    message("Only a session takes an imported reference (audio files come with theirs)", true);
    return false;
  }
  e.spec = session + ":" + reference_path;
  e.title = QFileInfo(session).fileName() + " + " + QFileInfo(reference_path).fileName();
  e.state = Entry::State::kQueued;
  e.fields.reset();
  e.offset_accepted = false;
  load_queue_.push_back(index);
  report_.reset();
  refreshCollect();
  return true;
}

void CalibrateWorkspace::removeRecording(int index) {
  if (index < 0 || index >= static_cast<int>(entries_.size())) return;
  const auto state = entries_[static_cast<std::size_t>(index)].state;
  if (state == Entry::State::kRecording || state == Entry::State::kLoading) {
    message("Wait until it is recorded and loaded", true);
    return;
  }
  entries_.erase(entries_.begin() + index);
  // Indices into entries_ held elsewhere follow the removal.
  std::deque<int> queue;
  for (const int q : load_queue_)
    if (q != index) queue.push_back(q > index ? q - 1 : q);
  load_queue_ = queue;
  for (int& j : job_entries_)
    if (j > index) --j;
  if (recording_entry_ > index) --recording_entry_;
  report_.reset();
  refreshCollect();
}

void CalibrateWorkspace::setValidation(int index, bool validation) {
  if (index < 0 || index >= static_cast<int>(entries_.size())) return;
  entries_[static_cast<std::size_t>(index)].validation = validation;
  report_.reset();
  refreshCollect();
}

void CalibrateWorkspace::startNextLoad() {
  if (jobs_.busy() || load_queue_.empty()) return;
  // Everything queued at once, a recording per core (io::load_recordings).
  job_entries_.assign(load_queue_.begin(), load_queue_.end());
  load_queue_.clear();
  std::vector<std::string> specs;
  for (const int index : job_entries_) {
    Entry& e = entries_[static_cast<std::size_t>(index)];
    e.state = Entry::State::kLoading;
    specs.push_back(e.spec.toStdString());
  }
  job_kind_ = JobKind::kLoad;
  job_loaded_ = std::make_shared<std::vector<io::LoadedRecording>>();
  auto out = job_loaded_;
  const std::string rig = simulated_ ? std::string() : source_options_.rig_path;
  const int threads = std::max(1, QThread::idealThreadCount());
  jobs_.start("load", [out, specs, rig, threads](const io::JobContext& job) {
    *out = io::load_recordings(specs, rig, {}, threads, job);
  });
  refreshCollect();
}

void CalibrateWorkspace::onJobDone(const io::JobOutcome& outcome) {
  const JobKind kind = job_kind_;
  job_kind_ = JobKind::kNone;
  if (kind == JobKind::kLoad) {
    for (std::size_t k = 0; k < job_entries_.size(); ++k) {
      const int index = job_entries_[k];
      if (index < 0 || index >= static_cast<int>(entries_.size())) continue;
      Entry& e = entries_[static_cast<std::size_t>(index)];
      e.fields.reset();
      io::LoadedRecording* got =
          job_loaded_ && k < job_loaded_->size() ? &(*job_loaded_)[k] : nullptr;
      if (!outcome.ok || !got || !got->fields) {
        e.state = Entry::State::kFailed;
        e.message = QString::fromStdString(got && !got->error.empty() ? got->error : outcome.error);
      } else if (rig_ && got->fields->rig_fingerprint != rig_fingerprint(*rig_)) {
        e.state = Entry::State::kFailed;
        e.message = QString(
                        "recorded with another rig than the one being calibrated (its "
                        "fingerprint %1, this rig's %2)")
                        .arg(QString::fromStdString(got->fields->rig_fingerprint).left(12),
                             QString::fromStdString(rig_fingerprint(*rig_)).left(12));
      } else {
        e.state = Entry::State::kLoaded;
        e.message.clear();
        e.fields = std::make_shared<io::RecordingFields>(std::move(*got->fields));
        e.offset_accepted = e.fields->reference == nullptr;  // stored per frame: same clock
        e.alignment_message.clear();
      }
      if (e.state == Entry::State::kFailed) message(e.title + ": " + e.message, true);
    }
    job_entries_.clear();
    job_loaded_.reset();
    refreshCollect();
    refreshAlign();
  } else if (kind == JobKind::kAlign) {
    for (Entry& e : entries_)
      if (e.fields && e.fields->reference && !e.offset_accepted && e.alignment_message.isEmpty())
        e.offset_accepted = true;  // aligned by the job
    for (const auto& [index, error] : *job_align_errors_) {
      Entry& e = entries_[static_cast<std::size_t>(index)];
      e.offset_accepted = false;
      e.alignment_message = QString::fromStdString(error);
    }
    if (!outcome.ok) message(QString::fromStdString(outcome.error), true);
    refreshAlign();
  } else if (kind == JobKind::kTrain) {
    if (outcome.ok && *job_report_) {
      report_ = std::move(**job_report_);
      trained_ = *job_fields_;
      message(report_->cancelled ? "Cancelled: the weights are the best found so far" : "Trained");
    } else {
      message(QString("Training failed: %1").arg(QString::fromStdString(outcome.error)), true);
    }
    job_report_.reset();
    job_fields_.reset();
    refreshTrain();
    refreshResults();
  }
  for (GatedPage* p : pages_) p->changed();
}

std::vector<const io::RecordingFields*> CalibrateWorkspace::trained(bool validation) const {
  std::vector<const io::RecordingFields*> out;
  for (const auto& f : validation ? trained_.validate : trained_.train) out.push_back(f.get());
  return out;
}

std::vector<const io::RecordingFields*> CalibrateWorkspace::loaded(bool validation) const {
  std::vector<const io::RecordingFields*> out;
  for (const Entry& e : entries_)
    if (e.state == Entry::State::kLoaded && e.fields && e.validation == validation)
      out.push_back(e.fields.get());
  return out;
}

std::vector<calibration::PairCoverage> CalibrateWorkspace::coverage() const {
  std::vector<calibration::PairCoverage> out;
  if (!rig_) return out;
  calibration::CoverageLimits limits;
  if (max_distance_) limits.max_distance_m = max_distance_->value();
  const auto training = loaded(false);
  for (const std::string& name : io::pair_names(*rig_)) {
    calibration::PairCoverage c(limits);
    for (const io::RecordingFields* r : training)
      if (const io::PairSeries* p = r->find(name))
        for (std::size_t n = 0; n < p->time_s.size() && n < p->truth_m.size(); ++n)
          c.add(p->truth_m[n], p->valid[n] != 0);
    out.push_back(c);
  }
  return out;
}

bool CalibrateWorkspace::collectPageComplete() const {
  if (busy()) return false;
  bool any_training = false;
  for (const Entry& e : entries_) {
    if (e.state != Entry::State::kLoaded) return false;  // refused or waiting for a reference
    any_training = any_training || !e.validation;
  }
  if (!any_training) return false;
  for (const auto& c : coverage())
    if (c.verdict() == calibration::PairCoverage::Verdict::kTooFew) return false;
  return true;
}

void CalibrateWorkspace::refreshCollect() {
  if (!entry_table_) return;
  if (rig_ && wand_pair_->count() != static_cast<int>(io::pair_names(*rig_).size())) {
    wand_pair_->clear();
    for (const auto& n : io::pair_names(*rig_)) wand_pair_->addItem(QString::fromStdString(n));
  }
  record_button_->setText(acquisition_.recording() ? "Stop" : "Record");
  record_button_->setEnabled(has_live_source_ && !acquisition_.stopping());
  entry_table_->setRowCount(static_cast<int>(entries_.size()));
  for (int i = 0; i < static_cast<int>(entries_.size()); ++i) {
    const Entry& e = entries_[static_cast<std::size_t>(i)];
    entry_table_->setItem(i, 0, cell(e.title));
    entry_table_->item(i, 0)->setToolTip(e.spec);
    entry_table_->setItem(i, 1, cell(e.validation ? "validation" : "training"));
    entry_table_->setItem(i, 2, cell(e.motion));
    entry_table_->setItem(
        i, 3, number_cell(e.fields ? QString("%1 s").arg(e.fields->duration_s, 0, 'f', 1) : ""));
    QString state = state_text(e.state);
    if (!e.message.isEmpty()) state += ": " + e.message;
    entry_table_->setItem(i, 4, cell(state));
    entry_table_->item(i, 4)->setToolTip(state);
    if (e.state == Entry::State::kFailed || e.state == Entry::State::kNeedsReference)
      entry_table_->item(i, 4)->setForeground(QColor(176, 0, 32));
  }
  entry_table_->resizeColumnsToContents();

  const bool loading = job_kind_ == JobKind::kLoad && jobs_.busy();
  load_progress_->setVisible(loading || !load_queue_.empty());
  if (!rig_) return;
  const auto names = io::pair_names(*rig_);
  const auto cov = coverage();
  coverage_table_->setRowCount(static_cast<int>(names.size()));
  QStringList problems, warnings;
  for (const Entry& e : entries_)
    if (e.state == Entry::State::kFailed)
      problems << e.title + ": " + e.message;
    else if (e.state == Entry::State::kNeedsReference)
      problems << e.title + ": import its optical reference (Import reference…)";
  for (int i = 0; i < static_cast<int>(names.size()); ++i) {
    const auto& c = cov[static_cast<std::size_t>(i)];
    coverage_table_->setItem(i, 0,
                             cell(QString::fromStdString(names[static_cast<std::size_t>(i)])));
    coverage_table_->setItem(i, 1, number_cell(QString::number(c.in_range())));
    coverage_table_->setItem(
        i, 2,
        number_cell(c.in_range() ? QString("%1 – %2").arg(cm(c.min_m(), 1), cm(c.max_m(), 1))
                                 : QString("—")));
    const QString verdict = QString::fromStdString(c.message());
    coverage_table_->setItem(i, 3, cell(verdict.isEmpty() ? "ok" : verdict));
    coverage_table_->item(i, 3)->setToolTip(verdict);
    const QColor color =
        c.verdict() == calibration::PairCoverage::Verdict::kTooFew   ? QColor(176, 0, 32)
        : c.verdict() == calibration::PairCoverage::Verdict::kNarrow ? QColor(160, 100, 0)
                                                                     : QColor(30, 120, 40);
    coverage_table_->item(i, 3)->setForeground(color);
    const QString pair = QString::fromStdString(names[static_cast<std::size_t>(i)]);
    if (c.verdict() == calibration::PairCoverage::Verdict::kTooFew)
      problems << pair + ": " + verdict;
    else if (c.verdict() == calibration::PairCoverage::Verdict::kNarrow)
      warnings << pair + ": " + verdict;
  }
  coverage_table_->resizeColumnsToContents();
  if (coverage_table_->currentRow() < 0 && !names.empty()) coverage_table_->selectRow(0);
  const int row = std::max(0, coverage_table_->currentRow());
  const auto& c = cov[static_cast<std::size_t>(row)];
  std::vector<double> x, y;
  histogram_curve(c, x, y);
  histogram_->setCurveData(histogram_curve_, x, y);
  histogram_->setCurveName(
      histogram_curve_,
      QString("training, %1").arg(QString::fromStdString(names[static_cast<std::size_t>(row)])));
  refreshLiveCoverage();
  if (!busy() && !entries_.empty()) {
    const bool any_training =
        std::any_of(entries_.begin(), entries_.end(), [](const Entry& e) { return !e.validation; });
    if (!any_training) problems << "no training recording yet";
    if (!problems.isEmpty())
      show_message(collect_message_, problems.join("\n"), true);
    else
      show_message(collect_message_,
                   warnings.isEmpty() ? QString("Every pair is covered; Next aligns the references")
                                      : "Warnings:\n" + warnings.join("\n"),
                   false);
  } else if (entries_.empty()) {
    show_message(collect_message_,
                 "Record or add at least one training recording (and, to judge the calibration, a "
                 "validation recording).",
                 false);
  }
  if (!pages_.empty()) pages_[kCollectPage]->changed();
}

void CalibrateWorkspace::refreshLiveCoverage() {
  if (!live_label_) return;
  histogram_->setCurveVisible(live_histogram_curve_, live_coverage_.has_value());
  if (!live_coverage_) {
    live_label_->clear();
    histogram_->setCurveData(live_histogram_curve_, {}, {});
    histogram_->refresh();
    return;
  }
  const auto& c = *live_coverage_;
  const double t =
      acquisition_.engine() ? acquisition_.engine()->stats().frames_in * 1.0 / 93.75 : 0.0;
  live_label_->setText(QString("%1 s — %2: %3 samples in range%4")
                           .arg(t, 0, 'f', 1)
                           .arg(live_pair_)
                           .arg(c.in_range())
                           .arg(c.in_range()
                                    ? QString(", %1–%2 cm").arg(cm(c.min_m(), 1), cm(c.max_m(), 1))
                                    : QString()));
  std::vector<double> x, y;
  histogram_curve(c, x, y);
  histogram_->setCurveData(live_histogram_curve_, x, y);
  histogram_->setCurveName(live_histogram_curve_, "this recording, " + live_pair_);
  histogram_->refresh();
}

void CalibrateWorkspace::tick() {
  if (acquisition_.is_open()) {
    const io::AcquisitionEvent ev = acquisition_.poll();
    if (acquisition_.running() && acquisition_.engine()) {
      int pair_index = -1;
      if (rig_ && live_coverage_) {
        const auto names = io::pair_names(*rig_);
        const auto it = std::find(names.begin(), names.end(), live_pair_.toStdString());
        if (it != names.end()) pair_index = static_cast<int>(it - names.begin());
      }
      acquisition_.engine()->poll_results(
          [&](const FrameResult& r, const std::vector<double>& reference) {
            if (pair_index < 0 || !live_coverage_ || !r.window_full) return;
            const auto k = static_cast<std::size_t>(pair_index);
            if (k < r.pairs.size() && k < reference.size())
              live_coverage_->add(reference[k], r.pairs[k].valid);
          });
      if (live_coverage_) refreshLiveCoverage();
    }
    if (ev.kind != io::AcquisitionEvent::Kind::kNone) onAcquisitionEvent(ev);
  }
  if (jobs_.busy()) {
    const int percent = static_cast<int>(100.0 * jobs_.progress());
    if (load_progress_) load_progress_->setValue(percent);
    if (train_progress_ && job_kind_ == JobKind::kTrain) train_progress_->setValue(percent);
    if (auto outcome = jobs_.take_outcome()) onJobDone(*outcome);
  }
  if (!jobs_.busy()) startNextLoad();
  if (job_kind_ == JobKind::kTrain) refreshTrain();
}

void CalibrateWorkspace::refreshAll() {
  refreshCollect();
  refreshAlign();
  refreshTrain();
  refreshResults();
  for (GatedPage* p : pages_) p->changed();
}

}  // namespace metrack::ui
