#include "ui/live/source_panel.h"

#include <algorithm>
#include <set>

#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QVBoxLayout>

#include "io/rig_json.h"
#include "ui/live/wiring_dialog.h"

namespace metrack::ui {

namespace {
QWidget* with_browse(QWidget* parent, QLineEdit* edit, const std::function<void()>& browse) {
  auto* w = new QWidget(parent);
  auto* h = new QHBoxLayout(w);
  h->setContentsMargins(0, 0, 0, 0);
  h->addWidget(edit, 1);
  auto* b = new QPushButton("…", w);
  b->setMaximumWidth(32);
  b->setToolTip("Browse");
  QObject::connect(b, &QPushButton::clicked, w, browse);
  h->addWidget(b);
  return w;
}
}  // namespace

SourcePanel::SourcePanel(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  v->setContentsMargins(6, 6, 6, 6);
  kind_ = new QComboBox(this);
  kind_->setObjectName("sourceKind");
  kind_->addItem("Simulated rig");
  kind_->addItem("Audio interface");
  kind_->addItem("Replay a recording");
  v->addWidget(kind_);
  pages_ = new QStackedWidget(this);
  v->addWidget(pages_);
  // The calibration applies to whichever source runs.
  auto* cal_row = new QWidget(this);
  auto* cf = new QFormLayout(cal_row);
  cf->setContentsMargins(0, 0, 0, 0);
  calibration_ = new QLineEdit(cal_row);
  calibration_->setObjectName("calibrationFile");
  calibration_->setPlaceholderText("none");
  calibration_->setToolTip(
      "metrack calibrate's JSON (27 weights and element phases per pair), applied "
      "to the running source. None: uncalibrated; a replayed session applies "
      "the calibration it was recorded with.");
  cf->addRow("Calibration:", with_browse(cal_row, calibration_, [this] {
               const QString f = QFileDialog::getOpenFileName(
                   this, "Calibration", calibration_->text(), "Calibration (*.json)");
               if (!f.isEmpty()) calibration_->setText(f);
             }));
  estimator_ = new QComboBox(cal_row);
  estimator_->setObjectName("estimator");
  estimator_->addItem("automatic (the calibration's, else paper)", QString());
  estimator_->addItem("paper (no delay)", QString("paper"));
  estimator_->addItem("precise (results 53 ms later)", QString("precise"));
  estimator_->setToolTip(
      "paper: the paper's estimator, each frame's result at once. precise: the carriers "
      "fitted with amplitude slopes and the field smoothed over frames, closer to the truth, "
      "every result 53 ms later. A calibration is applied with the estimator it was trained "
      "with; the recording stores the estimator.");
  cf->addRow("Estimator:", estimator_);
  v->addWidget(cal_row);
  wiring_ = new QPushButton("Check wiring…", this);
  wiring_->setObjectName("checkWiring");
  wiring_->setToolTip(
      "Plays a short tone on each coil's output in turn and measures every input: says where "
      "each coil is heard and whether that is what the rig file says (metrack check-wiring).");
  v->addWidget(wiring_);
  connect(wiring_, &QPushButton::clicked, this, &SourcePanel::checkWiring);
  v->addStretch(1);

  // -- simulated rig
  auto* sim = new QWidget(pages_);
  auto* sf = new QFormLayout(sim);
  scenario_ = new QComboBox(sim);
  scenario_->setObjectName("simScenario");
  scenario_->addItem("gait (treadmill)", "gait");
  scenario_->addItem("wand around A0-S0", "wand");
  scenario_->addItem("static", "static");
  scenario_->addItem("standing still (static trial)", "stand");
  sf->addRow("Scenario:", scenario_);
  speed_ = new QComboBox(sim);
  speed_->setObjectName("simSpeed");
  speed_->addItem("1.0 m/s", 1.0);
  speed_->addItem("0.5 m/s", 0.5);
  sf->addRow("Speed:", speed_);
  characterized_ = new QCheckBox("characterized sensors (rig carrier phases: pose)", sim);
  characterized_->setObjectName("simCharacterized");
  characterized_->setToolTip(
      "The simulated rig's rig.json carries every element's carrier_phase_deg, as a "
      "characterization measures them: absolute signs, so every pair has a full relative pose.");
  sf->addRow(characterized_);
  auto* note =
      new QLabel("Paced in real time; reference distances are the simulator's truth.", sim);
  note->setWordWrap(true);
  note->setStyleSheet("color: gray");
  sf->addRow(note);
  pages_->addWidget(sim);
  connect(scenario_, &QComboBox::currentIndexChanged, this,
          [this] { speed_->setEnabled(scenario_->currentData().toString() == "gait"); });

  // -- audio interface
  auto* audio = new QWidget(pages_);
  auto* af = new QFormLayout(audio);
  host_api_ = new QComboBox(audio);
  host_api_->addItem("any host API", QString());
  af->addRow("Host API:", host_api_);
  device_ = new QComboBox(audio);
  device_->addItem("default device", QString());
  af->addRow("Device:", device_);
  refresh_ = new QPushButton("Refresh devices", audio);
  af->addRow("", refresh_);
  rig_ = new QLineEdit(audio);
  rig_->setObjectName("audioRig");
  rig_->setPlaceholderText("rig.json (which channel is which coil and element)");
  af->addRow("Rig:", with_browse(audio, rig_, [this] {
               const QString f =
                   QFileDialog::getOpenFileName(this, "Rig", rig_->text(), "Rig (*.json)");
               if (!f.isEmpty()) setRigPath(f);
             }));
  check_ = new QLabel("Refresh the devices to check them against the rig.", audio);
  check_->setWordWrap(true);
  check_->setTextFormat(Qt::RichText);
  af->addRow("Check:", check_);
  pages_->addWidget(audio);
  connect(refresh_, &QPushButton::clicked, this, &SourcePanel::refreshDevices);
  connect(host_api_, &QComboBox::currentIndexChanged, this, &SourcePanel::fillDevices);
  connect(device_, &QComboBox::currentIndexChanged, this, [this] { updateCheck(); });
  connect(rig_, &QLineEdit::editingFinished, this, [this] {
    updateCheck();
    emit rigPathChanged(rig_->text());
  });

  // -- replay
  auto* replay = new QWidget(pages_);
  auto* rf = new QFormLayout(replay);
  replay_file_ = new QLineEdit(replay);
  replay_file_->setObjectName("replayFile");
  replay_file_->setPlaceholderText("session .h5, or an audio file (WAV, RF64, FLAC, …)");
  rf->addRow("File:", with_browse(replay, replay_file_, [this] {
               const QString f = QFileDialog::getOpenFileName(
                   this, "Recording", replay_file_->text(),
                   "Recordings (*.h5 *.hdf5 *.wav *.w64 *.rf64 *.caf *.flac);;All files (*)");
               if (!f.isEmpty()) replay_file_->setText(f);
             }));
  replay_rig_ = new QLineEdit(replay);
  replay_rig_->setPlaceholderText("rig.json (audio files; a session has its own)");
  rf->addRow("Rig:", with_browse(replay, replay_rig_, [this] {
               const QString f =
                   QFileDialog::getOpenFileName(this, "Rig", replay_rig_->text(), "Rig (*.json)");
               if (!f.isEmpty()) setRigPath(f);
             }));
  reference_ = new QLineEdit(replay);
  reference_->setPlaceholderText("optional optical reference (*.tsv)");
  rf->addRow("Reference:", with_browse(replay, reference_, [this] {
               const QString f = QFileDialog::getOpenFileName(
                   this, "Optical reference", reference_->text(), "Reference (*.tsv)");
               if (!f.isEmpty()) reference_->setText(f);
             }));
  real_time_ = new QCheckBox("at recorded speed (1×)", replay);
  real_time_->setToolTip("Off: as fast as the engine takes it (the views then skip results)");
  real_time_->setObjectName("replayRealTime");
  real_time_->setChecked(true);
  rf->addRow("", real_time_);
  // Seek (the Review workspace's "Play from here" fills it in): the replay
  // starts a pre-roll before this time, so the frames from it on are the
  // recorded ones (io::SourceOptions::replay_from_s).
  replay_from_ = new QDoubleSpinBox(replay);
  replay_from_->setObjectName("replayFrom");
  replay_from_->setRange(0.0, 1e7);
  replay_from_->setDecimals(2);
  replay_from_->setSuffix(" s");
  replay_from_->setSpecialValueText("the beginning");
  replay_from_->setToolTip(
      "Where the replay starts. It reads from a quarter of a second before, so that the 40 ms "
      "window and the equalizer have settled; a replay that does not start at the beginning "
      "cannot be recorded.");
  rf->addRow("Start at:", replay_from_);
  pages_->addWidget(replay);

  connect(kind_, &QComboBox::currentIndexChanged, pages_, &QStackedWidget::setCurrentIndex);
  connect(kind_, &QComboBox::currentIndexChanged, this, [this] { setLocked(locked_); });
}

void SourcePanel::checkWiring() {
  if (kind() == kReplay) return;
  io::CheckWiringOptions o;
  o.source = options();
  o.source.sim_fail_after_s.reset();
  if (wiring_dialog_ != nullptr) wiring_dialog_->deleteLater();
  wiring_dialog_ = new WiringDialog(o, this);
  wiring_dialog_->setAttribute(Qt::WA_DeleteOnClose, false);
  connect(wiring_dialog_, &WiringDialog::finished, this, [this](bool agrees) {
    emit message(agrees ? "wiring check: the wiring agrees with the rig"
                        : "wiring check: " + wiring_dialog_->summary());
  });
  wiring_dialog_->open();
}

io::SourceOptions SourcePanel::options() const {
  io::SourceOptions o;
  switch (kind()) {
    case kSimulated:
      o.kind = io::SourceKind::kSimulated;
      o.simulation.scenario = scenario_->currentData().toString().toStdString();
      o.simulation.speed_m_per_s = speed_->currentData().toDouble();
      o.simulation.rig_phases = characterized_->isChecked();
      o.sim_fail_after_s = sim_fail_after_s_;
      break;
    case kAudio: {
      o.kind = io::SourceKind::kAudioInterface;
      o.device_name = device_->currentData().toString().toStdString();
      o.host_api = host_api_->currentData().toString().toStdString();
      o.rig_path = rig_->text().trimmed().toStdString();
      break;
    }
    case kReplay:
      o.kind = io::SourceKind::kReplay;
      o.replay_path = replay_file_->text().trimmed().toStdString();
      o.rig_path = replay_rig_->text().trimmed().toStdString();
      o.reference_path = reference_->text().trimmed().toStdString();
      if (QString::fromStdString(o.replay_path).endsWith(".h5")) {
        o.rig_path.clear();  // the session's own rig and reference
        o.reference_path.clear();
      }
      o.real_time = real_time_->isChecked();
      if (replay_from_->value() > 0.0) o.replay_from_s = replay_from_->value();
      break;
  }
  return o;
}

void SourcePanel::setCharacterizedSensors(bool on) {
  characterized_->setChecked(on);
}

void SourcePanel::setSimulation(const QString& scenario, double speed) {
  const int i = scenario_->findData(scenario);
  if (i >= 0) scenario_->setCurrentIndex(i);
  const int j = speed_->findData(speed);
  if (j >= 0) speed_->setCurrentIndex(j);
}

void SourcePanel::setReplay(const QString& file, bool real_time, const QString& rig,
                            const QString& reference, double from_s) {
  replay_file_->setText(file);
  replay_from_->setValue(std::max(0.0, from_s));
  real_time_->setChecked(real_time);
  if (!rig.isEmpty()) replay_rig_->setText(rig);
  reference_->setText(reference);
}

void SourcePanel::setRigPath(const QString& path) {
  rig_->setText(path);
  replay_rig_->setText(path);
  updateCheck();
  emit rigPathChanged(path);
}

void SourcePanel::setLocked(bool locked) {
  locked_ = locked;
  // A running source holds the device; a replay plays nothing.
  wiring_->setEnabled(!locked && kind() != kReplay);
  kind_->setEnabled(!locked);
  pages_->setEnabled(!locked);
  calibration_->setEnabled(!locked);
  estimator_->setEnabled(!locked);
}

void SourcePanel::setEstimator(const QString& name) {
  const int i = estimator_->findData(name);
  estimator_->setCurrentIndex(i >= 0 ? i : 0);
}

std::optional<Rig> SourcePanel::loadRig(QString* why) const {
  if (rig_->text().trimmed().isEmpty()) {
    *why = "no rig chosen";
    return std::nullopt;
  }
  try {
    return io::read_rig_file(rig_->text().trimmed().toStdString());
  } catch (const std::exception& e) {
    *why = QString::fromUtf8(e.what());
    return std::nullopt;
  }
}

void SourcePanel::refreshDevices() {
  QString why;
  const auto rig = loadRig(&why);
  io::DeviceQuery q;
  if (rig) {
    q.sample_rate_hz = rig->sample_rate_hz;
    q.input_channels = rig->required_input_channels();
    q.output_channels = rig->required_output_channels();
  }
  try {
    devices_ = io::list_audio_devices(q);
  } catch (const std::exception& e) {
    devices_.clear();
    emit message(QString("audio devices: %1").arg(e.what()));
  }
  std::set<std::string> apis;
  for (const auto& d : devices_) apis.insert(d.host_api);
  const QString keep = host_api_->currentData().toString();
  {
    const QSignalBlocker b(host_api_);
    host_api_->clear();
    host_api_->addItem("any host API", QString());
    for (const auto& a : apis)
      host_api_->addItem(QString::fromStdString(a), QString::fromStdString(a));
    const int i = host_api_->findData(keep);
    host_api_->setCurrentIndex(i >= 0 ? i : 0);
  }
  fillDevices();
  emit message(QString("%1 audio devices found").arg(devices_.size()));
}

void SourcePanel::fillDevices() {
  const QString api = host_api_->currentData().toString();
  {
    const QSignalBlocker b(device_);
    device_->clear();
    device_->addItem("default device", QString());
    for (const auto& d : devices_)
      if (api.isEmpty() || QString::fromStdString(d.host_api) == api)
        device_->addItem(QString("%1 (%2 in, %3 out)")
                             .arg(QString::fromStdString(d.name))
                             .arg(d.max_input_channels)
                             .arg(d.max_output_channels),
                         QString::fromStdString(d.name));
  }
  updateCheck();
}

void SourcePanel::updateCheck() {
  QString why;
  const auto rig = loadRig(&why);
  const QString name = device_->currentData().toString();
  const QString api = host_api_->currentData().toString();
  const io::AudioDeviceEntry* dev = nullptr;
  for (const auto& d : devices_) {
    if (!api.isEmpty() && QString::fromStdString(d.host_api) != api) continue;
    if (name.isEmpty() ? d.default_input : QString::fromStdString(d.name) == name) {
      dev = &d;
      break;
    }
  }
  if (!rig) {
    check_->setText(QString("<span style='color:#b35c00'>Rig: %1</span>").arg(why.toHtmlEscaped()));
    return;
  }
  if (!dev) {
    check_->setText(
        QString("The rig needs %1 inputs and %2 outputs at %3 Hz. %4")
            .arg(rig->required_input_channels())
            .arg(rig->required_output_channels())
            .arg(rig->sample_rate_hz, 0, 'f', 0)
            .arg(devices_.empty() ? "Refresh the devices to check one." : "Pick a device."));
    return;
  }
  check_->setText(checkLines(*rig, *dev).join("<br>"));
}

QStringList SourcePanel::checkLines(const Rig& rig, const io::AudioDeviceEntry& dev) {
  QStringList lines;
  auto line = [&](const char* colour, const char* mark, const QString& text) {
    lines << QString("<span style='color:%1'>%2 %3</span>").arg(colour, mark, text);
  };
  auto pass = [&](bool good, const QString& text) {
    line(good ? "#0b7d2b" : "#c81e1e", good ? "✓" : "✗", text);
  };
  const int need_in = rig.required_input_channels(), need_out = rig.required_output_channels();
  pass(dev.max_input_channels >= need_in,
       QString("%1 inputs (rig needs %2)").arg(dev.max_input_channels).arg(need_in));
  pass(dev.max_output_channels >= need_out,
       QString("%1 outputs (rig needs %2)").arg(dev.max_output_channels).arg(need_out));
  // The rate is checked with the rig's channel count: with too few channels
  // there is no rate to report (the channel line above says why).
  const QString rate = QString::number(rig.sample_rate_hz, 'f', 0) + " Hz";
  const auto rate_line = [&](const char* direction, bool enough, bool supported,
                             const std::string& note) {
    if (!enough) {
      line("gray", "–", QString("%1 %2: not checked (too few %2 channels)").arg(rate, direction));
      return;
    }
    pass(supported,
         QString("%1 %2%3")
             .arg(rate, direction)
             .arg(note.empty() ? QString() : ": " + QString::fromStdString(note).toHtmlEscaped()));
  };
  rate_line("input", dev.max_input_channels >= need_in, dev.input_rate_supported, dev.input_note);
  rate_line("output", dev.max_output_channels >= need_out, dev.output_rate_supported,
            dev.output_note);
  return lines;
}

}  // namespace metrack::ui
