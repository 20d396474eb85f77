// The calibration wizard's page 2, collect (calibrate_workspace.h): recordings
// made now or added from files, their loading on the job runner, and the
// training recordings' coverage per pair.
#include "ui/calibrate/calibrate_workspace.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSplitter>
#include <QTableWidget>
#include <QThread>
#include <QVBoxLayout>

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
  histogram_->setObjectName("calibrationCoverageHistogram");
  histogram_->setYAuto(true, 10.0);
  histogram_->setYFloor(0.0);  // counts: from 0 up, also with none yet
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

}  // namespace metrack::ui
