#pragma once
// The characterization workbench's setup panel: where the samples come from
// (the simulated bench, an audio interface, a replay), which element sits in
// the coil, the Helmholtz coil and its driver, the reference magnetometer,
// the noise band and level (shown also as the coil's field), fades and clip
// protection. Produces io::BenchSourceOptions and io::BenchSetup; opens
// nothing itself. A change of any value the averages depend on emits
// averagingInvalidated() (the workspace then starts the averages again).
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QSpinBox>
#include <QStackedWidget>
#include <QWidget>

#include "io/acquisition/bench.h"

namespace metrack::ui {

class BenchSetupPanel : public QWidget {
  Q_OBJECT
 public:
  explicit BenchSetupPanel(QWidget* parent = nullptr);

  io::BenchSourceOptions sourceOptions() const;
  io::BenchSetup setup() const;
  // The element in the coil (the queue moves it on). On the simulated bench
  // a Table A1 name also puts that element into the simulated coil.
  void setElement(const QString& name);
  QString element() const;
  // The simulated bench's element in the coil (a Table A1 name or "new"); it
  // follows element() and element() follows it, so the two never differ.
  QString simulatedElement() const;
  // Names offered for the element (a rig's elements, else Table A1's).
  void setElementNames(const QStringList& names);
  void setSourceKind(io::BenchSourceKind kind);
  void setSimulated(const QString& element, int seed, bool fast);
  void setReplay(const QString& path, bool fast);
  void setNoiseLevel(double rms_v);
  void setReferenceSensitivity(double v_per_t);
  void setLocked(bool locked);  // while the noise runs: source fixed, parameters flush averages

 signals:
  void averagingInvalidated();

 private:
  void updateField();

  QComboBox* kind_ = nullptr;
  QStackedWidget* pages_ = nullptr;
  QComboBox* sim_element_ = nullptr;
  QSpinBox* seed_ = nullptr;
  QCheckBox* fast_ = nullptr;
  QLineEdit* device_ = nullptr;
  QLineEdit* host_api_ = nullptr;
  QSpinBox* noise_out_ = nullptr;
  QSpinBox* me_in_ = nullptr;
  QSpinBox* ref_in_ = nullptr;
  QLineEdit* replay_ = nullptr;
  QComboBox* element_ = nullptr;
  QDoubleSpinBox* coil_ = nullptr;       // uT/A on screen
  QDoubleSpinBox* driver_ = nullptr;     // A/V
  QDoubleSpinBox* reference_ = nullptr;  // V/T
  QDoubleSpinBox* me_fs_ = nullptr;
  QDoubleSpinBox* ref_fs_ = nullptr;
  QDoubleSpinBox* low_ = nullptr;
  QDoubleSpinBox* high_ = nullptr;
  QDoubleSpinBox* level_ = nullptr;  // V rms
  QLabel* field_ = nullptr;
  QDoubleSpinBox* fade_ = nullptr;
  QCheckBox* clip_ = nullptr;
  QLineEdit* operator_ = nullptr;
  QLineEdit* notes_ = nullptr;
};

}  // namespace metrack::ui
