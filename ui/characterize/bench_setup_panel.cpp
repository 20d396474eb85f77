#include "ui/characterize/bench_setup_panel.h"

#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QPushButton>
#include <QVBoxLayout>

namespace metrack::ui {

namespace {

QDoubleSpinBox* spin(double lo, double hi, double value, int decimals, const QString& suffix,
                     QWidget* parent) {
  auto* s = new QDoubleSpinBox(parent);
  s->setRange(lo, hi);
  s->setDecimals(decimals);
  s->setValue(value);
  s->setSuffix(suffix);
  s->setKeyboardTracking(false);  // one change per edit, not per keystroke
  return s;
}

QStringList table_a1_names() {
  QStringList names;
  for (int s = 0; s < 4; ++s)
    for (const char* axis : {"X", "Y", "Z"}) names << QString("S%1-%2").arg(s).arg(axis);
  return names;
}

}  // namespace

BenchSetupPanel::BenchSetupPanel(QWidget* parent) : QWidget(parent) {
  auto* top = new QVBoxLayout(this);
  top->setContentsMargins(6, 6, 6, 6);

  auto* source_box = new QGroupBox("Source", this);
  auto* source_form = new QVBoxLayout(source_box);
  kind_ = new QComboBox(source_box);
  kind_->setObjectName("benchSourceKind");
  kind_->addItems({"Simulated bench", "Audio interface", "Replay of a sweep"});
  source_form->addWidget(kind_);
  pages_ = new QStackedWidget(source_box);
  source_form->addWidget(pages_);

  auto* sim_page = new QWidget(pages_);
  auto* sim_form = new QFormLayout(sim_page);
  sim_form->setContentsMargins(0, 0, 0, 0);
  sim_element_ = new QComboBox(sim_page);
  sim_element_->setObjectName("simElement");
  sim_element_->addItems(table_a1_names());
  sim_element_->addItem("new");
  sim_element_->setToolTip(
      "The element in the simulated coil: Table A1's, or \"new\": a new "
      "sensor with fc, fb, G and S drawn within Table A1's ranges");
  seed_ = new QSpinBox(sim_page);
  seed_->setRange(1, 1000000);
  fast_ = new QCheckBox("as fast as possible (simulated bench, replay)", source_box);
  fast_->setObjectName("benchFast");
  sim_form->addRow("Element in the coil", sim_element_);
  sim_form->addRow("Seed", seed_);
  pages_->addWidget(sim_page);

  auto* audio_page = new QWidget(pages_);
  auto* audio_form = new QFormLayout(audio_page);
  audio_form->setContentsMargins(0, 0, 0, 0);
  device_ = new QLineEdit(audio_page);
  device_->setPlaceholderText("default device (part of its name)");
  host_api_ = new QLineEdit(audio_page);
  host_api_->setPlaceholderText("any host API (ALSA, JACK, …)");
  noise_out_ = new QSpinBox(audio_page);
  noise_out_->setRange(0, 63);
  audio_form->addRow("Device", device_);
  audio_form->addRow("Host API", host_api_);
  audio_form->addRow("Coil output channel", noise_out_);
  pages_->addWidget(audio_page);

  auto* replay_page = new QWidget(pages_);
  auto* replay_form = new QHBoxLayout(replay_page);
  replay_form->setContentsMargins(0, 0, 0, 0);
  replay_ = new QLineEdit(replay_page);
  replay_->setObjectName("benchReplayPath");
  replay_->setPlaceholderText("characterization.wav");
  auto* browse = new QPushButton("…", replay_page);
  browse->setMaximumWidth(32);
  replay_form->addWidget(replay_);
  replay_form->addWidget(browse);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, "Replay a sweep", replay_->text(),
                                                   "Sweep recordings (*.wav *.flac *.w64)");
    if (!f.isEmpty()) replay_->setText(f);
  });
  pages_->addWidget(replay_page);

  auto* channels = new QWidget(source_box);
  auto* channel_form = new QFormLayout(channels);
  channel_form->setContentsMargins(0, 0, 0, 0);
  me_in_ = new QSpinBox(channels);
  me_in_->setRange(0, 63);
  ref_in_ = new QSpinBox(channels);
  ref_in_->setRange(0, 63);
  ref_in_->setValue(1);
  channel_form->addRow("ME input channel", me_in_);
  channel_form->addRow("Reference input channel", ref_in_);
  source_form->addWidget(channels);
  source_form->addWidget(fast_);
  connect(kind_, &QComboBox::currentIndexChanged, this, [this, channels](int i) {
    pages_->setCurrentIndex(i);
    channels->setEnabled(i != 0);  // the simulated bench: 0 = ME, 1 = reference
  });
  channels->setEnabled(false);
  top->addWidget(source_box);

  auto* bench_box = new QGroupBox("Element and bench", this);
  auto* form = new QFormLayout(bench_box);
  element_ = new QComboBox(bench_box);
  element_->setObjectName("benchElement");
  element_->setEditable(true);
  element_->addItems(table_a1_names());
  element_->setToolTip("The element's name in the rig (S0-X …) or any name for a new sensor");
  form->addRow("Element", element_);
  // One element choice: the simulated coil holds the element being
  // characterized (a name of Table A1), and choosing the coil's element names it.
  connect(element_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
    const int i = sim_element_->findText(name.trimmed());
    if (i >= 0 && i != sim_element_->currentIndex()) sim_element_->setCurrentIndex(i);
  });
  connect(sim_element_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
    if (name != "new" && element_->currentText().trimmed() != name) element_->setCurrentText(name);
  });
  coil_ = spin(0.0, 1e6, 500.0, 1, " µT/A", bench_box);
  coil_->setToolTip("Helmholtz coil constant (field at the centre per ampere); 0 if unknown");
  driver_ = spin(0.0, 100.0, 0.1, 4, " A/V", bench_box);
  driver_->setToolTip("Coil driver transconductance (amperes per volt at its input); 0 if unknown");
  reference_ = spin(1.0, 1e9, 2e4, 1, " V/T", bench_box);
  reference_->setObjectName("referenceSensitivity");
  reference_->setToolTip("Flat sensitivity of the reference magnetometer (20 mV/µT = 20000 V/T)");
  me_fs_ = spin(1e-3, 100.0, 1.0, 3, " V", bench_box);
  me_fs_->setToolTip("Volts at the ME input's full scale (sample value 1.0)");
  ref_fs_ = spin(1e-3, 100.0, 1.0, 3, " V", bench_box);
  form->addRow("Coil constant", coil_);
  form->addRow("Coil driver", driver_);
  form->addRow("Reference sensitivity", reference_);
  form->addRow("ME input full scale", me_fs_);
  form->addRow("Reference full scale", ref_fs_);
  top->addWidget(bench_box);

  auto* noise_box = new QGroupBox("Noise", this);
  auto* noise_form = new QFormLayout(noise_box);
  low_ = spin(100.0, 23000.0, 6000.0, 0, " Hz", noise_box);
  high_ = spin(100.0, 23900.0, 9000.0, 0, " Hz", noise_box);
  auto* band = new QWidget(noise_box);
  auto* band_row = new QHBoxLayout(band);
  band_row->setContentsMargins(0, 0, 0, 0);
  band_row->addWidget(low_);
  band_row->addWidget(new QLabel("–", band));
  band_row->addWidget(high_);
  level_ = spin(0.001, 1.0, 0.1, 3, " V rms", noise_box);
  level_->setObjectName("noiseLevel");
  field_ = new QLabel(noise_box);
  field_->setObjectName("coilField");
  fade_ = spin(0.0, 5.0, 0.05, 2, " s", noise_box);
  clip_ = new QCheckBox("stop the noise when an input clips", noise_box);
  clip_->setChecked(true);
  noise_form->addRow("Band", band);
  noise_form->addRow("Level", level_);
  noise_form->addRow("Field in the coil", field_);
  noise_form->addRow("Fade in/out", fade_);
  noise_form->addRow("Clip protection", clip_);
  top->addWidget(noise_box);

  auto* who = new QGroupBox("Session", this);
  auto* who_form = new QFormLayout(who);
  operator_ = new QLineEdit(who);
  notes_ = new QLineEdit(who);
  who_form->addRow("Operator", operator_);
  who_form->addRow("Notes", notes_);
  top->addWidget(who);
  top->addStretch(1);

  for (QDoubleSpinBox* s : {coil_, driver_, reference_, me_fs_, ref_fs_, low_, high_, level_})
    connect(s, &QDoubleSpinBox::valueChanged, this, [this] {
      updateField();
      emit averagingInvalidated();
    });
  updateField();
}

void BenchSetupPanel::updateField() {
  const double t = level_->value() * driver_->value() * coil_->value() * 1e-6;
  field_->setText(t > 0.0 ? QString("%1 µT rms").arg(t * 1e6, 0, 'f', 2)
                          : QString("unknown (coil or driver 0)"));
}

io::BenchSourceOptions BenchSetupPanel::sourceOptions() const {
  io::BenchSourceOptions o;
  o.kind = static_cast<io::BenchSourceKind>(kind_->currentIndex());
  o.sim_element = sim_element_->currentText().toStdString();
  o.seed = static_cast<std::uint64_t>(seed_->value());
  o.fast = fast_->isChecked();
  o.device_name = device_->text().trimmed().toStdString();
  o.host_api = host_api_->text().trimmed().toStdString();
  o.noise_output_channel = noise_out_->value();
  o.sensor_input_channel = me_in_->value();
  o.reference_input_channel = ref_in_->value();
  o.replay_path = replay_->text().trimmed().toStdString();
  return o;
}

io::BenchSetup BenchSetupPanel::setup() const {
  io::BenchSetup s;
  s.element = element_->currentText().trimmed().toStdString();
  s.coil_t_per_a = coil_->value() * 1e-6;
  s.driver_a_per_v = driver_->value();
  s.reference_sensitivity_v_per_t = reference_->value();
  s.sensor_full_scale_v = me_fs_->value();
  s.reference_full_scale_v = ref_fs_->value();
  s.noise_low_hz = low_->value();
  s.noise_high_hz = high_->value();
  s.noise_rms_v = level_->value();
  s.fade_s = fade_->value();
  s.clip_protection = clip_->isChecked();
  s.operator_name = operator_->text().trimmed().toStdString();
  s.notes = notes_->text().trimmed().toStdString();
  return s;
}

void BenchSetupPanel::setElement(const QString& name) {
  element_->setCurrentText(name);
  const int i = sim_element_->findText(name);
  if (i >= 0) sim_element_->setCurrentIndex(i);
}

QString BenchSetupPanel::element() const {
  return element_->currentText().trimmed();
}

QString BenchSetupPanel::simulatedElement() const {
  return sim_element_->currentText();
}

void BenchSetupPanel::setElementNames(const QStringList& names) {
  const QString current = element();
  element_->clear();
  element_->addItems(names.isEmpty() ? table_a1_names() : names);
  element_->setCurrentText(current);
}

void BenchSetupPanel::setSourceKind(io::BenchSourceKind kind) {
  kind_->setCurrentIndex(static_cast<int>(kind));
}

void BenchSetupPanel::setSimulated(const QString& element, int seed, bool fast) {
  setSourceKind(io::BenchSourceKind::kSimulated);
  const int i = sim_element_->findText(element);
  if (i >= 0) sim_element_->setCurrentIndex(i);
  seed_->setValue(seed);
  fast_->setChecked(fast);
}

void BenchSetupPanel::setReplay(const QString& path, bool fast) {
  setSourceKind(io::BenchSourceKind::kReplay);
  replay_->setText(path);
  fast_->setChecked(fast);
}

void BenchSetupPanel::setNoiseLevel(double rms_v) {
  level_->setValue(rms_v);
}
void BenchSetupPanel::setReferenceSensitivity(double v) {
  reference_->setValue(v);
}

void BenchSetupPanel::setLocked(bool locked) {
  kind_->setEnabled(!locked);
  pages_->setEnabled(!locked);
  me_in_->setEnabled(!locked && kind_->currentIndex() != 0);
  ref_in_->setEnabled(!locked && kind_->currentIndex() != 0);
  element_->setEnabled(!locked);
  // The rest stays editable: a change flushes the averages.
}

}  // namespace metrack::ui
