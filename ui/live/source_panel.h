#pragma once
// The source selector: the simulated rig (default; scenario gait, wand or
// static, gait speed 0.5 or 1.0 m/s), an audio interface (host API and
// device from PortAudio's list, the rig file, and a check of the device's
// channels and rate against the rig), or the replay of a recording (a session
// .h5, or an audio file with its rig and optional optical reference).
// Produces io::SourceOptions for io::open_source(); opens nothing itself
// (the device list is probed only on Refresh: probing opens every device).
#include <optional>
#include <vector>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QStackedWidget>
#include <QWidget>

#include "core/rig.h"
#include "io/acquisition/source.h"
#include "io/device/device_list.h"

namespace metrack::ui {

class WiringDialog;

class SourcePanel : public QWidget {
  Q_OBJECT
 public:
  enum Kind { kSimulated = 0, kAudio = 1, kReplay = 2 };

  explicit SourcePanel(QWidget* parent = nullptr);

  io::SourceOptions options() const;
  Kind kind() const { return static_cast<Kind>(kind_->currentIndex()); }
  void setKind(Kind k) { kind_->setCurrentIndex(k); }
  void setSimulation(const QString& scenario, double speed_m_per_s);
  // Simulated rig: its rig.json carries the carrier phases (pose).
  void setCharacterizedSensors(bool on);
  // from_s > 0: start part-way (io::SourceOptions::replay_from_s).
  void setReplay(const QString& file, bool real_time, const QString& rig = {},
                 const QString& reference = {}, double from_s = 0.0);
  void setRigPath(const QString& path);
  QString rigPath() const { return rig_->text(); }
  // The calibration JSON the live pipeline applies (any source); empty = none
  // (a replayed session then applies its own stored one).
  QString calibrationPath() const { return calibration_->text().trimmed(); }
  void setCalibrationPath(const QString& path) { calibration_->setText(path); }
  // "paper", "precise", or empty: the calibration's estimator, else paper
  // (io::Acquisition::set_estimator).
  QString estimator() const { return estimator_->currentData().toString(); }
  void setEstimator(const QString& name);
  // Enables the controls while stopped; a running source keeps them locked.
  void setLocked(bool locked);
  // PortAudio's devices (probes; a fraction of a second) and the channel check.
  void refreshDevices();
  QString checkText() const { return check_->text(); }
  // Opens the wiring check's dialog for the chosen source (simulated rig or audio interface;
  // ui/live/wiring_dialog.h); the button does this while the source is stopped.
  void checkWiring();
  // The last wiring check's dialog (null before the first).
  WiringDialog* wiringDialog() const { return wiring_dialog_; }
  // The check's lines (HTML) of `device` against `rig`: the channel counts
  // and, apart from them, whether the rig's rate works. A rate that could not
  // be checked because the device has too few channels says so, not "needs
  // 18, has 2" after the rate.
  static QStringList checkLines(const Rig& rig, const io::AudioDeviceEntry& device);
  // Fault injection (tests): the simulated rig fails after this much audio.
  void setSimFailAfter(std::optional<double> seconds) { sim_fail_after_s_ = seconds; }

 signals:
  void rigPathChanged(const QString& path);
  void message(const QString& text);

 private:
  void updateCheck();
  void fillDevices();
  std::optional<Rig> loadRig(QString* why) const;

  QComboBox* kind_ = nullptr;
  QStackedWidget* pages_ = nullptr;
  // simulated
  QComboBox* scenario_ = nullptr;
  QComboBox* speed_ = nullptr;
  QCheckBox* characterized_ = nullptr;
  // audio
  QComboBox* host_api_ = nullptr;
  QComboBox* device_ = nullptr;
  QPushButton* refresh_ = nullptr;
  QLabel* check_ = nullptr;
  std::vector<io::AudioDeviceEntry> devices_;
  // shared by audio and replay of audio files
  QLineEdit* rig_ = nullptr;
  QLineEdit* replay_rig_ = nullptr;
  // replay
  QLineEdit* replay_file_ = nullptr;
  QLineEdit* reference_ = nullptr;
  QCheckBox* real_time_ = nullptr;
  QDoubleSpinBox* replay_from_ = nullptr;
  QLineEdit* calibration_ = nullptr;
  QComboBox* estimator_ = nullptr;
  std::optional<double> sim_fail_after_s_;
  QPushButton* wiring_ = nullptr;
  WiringDialog* wiring_dialog_ = nullptr;
  bool locked_ = false;
};

}  // namespace metrack::ui
