// The Calibrate workspace (calibrate_workspace.h): the wizard and its menus,
// the state the pages share, the job runner's outcomes and the timer. Each
// page is a file of its own: calibrate_rig_page.cpp (1), calibrate_collect_page.cpp (2),
// calibrate_align_page.cpp (3), calibrate_train_page.cpp (4),
// calibrate_results_page.cpp (5), calibrate_save_page.cpp (6).
#include "ui/calibrate/calibrate_workspace.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QRadioButton>
#include <QStatusBar>
#include <QWizard>

#include "core/error.h"
#include "io/distances_tsv.h"
#include "io/rig_json.h"
#include "ui/calibrate/gated_page.h"
#include "ui/calibrate/wizard_widgets.h"
#include "ui/plots/plot_widget.h"

namespace metrack::ui {

namespace {

using wizard::show_message;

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
