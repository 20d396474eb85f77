#pragma once
// The rig as a tree: acquisition constants, actuators with their coils
// (carrier, output and shunt channels, coil constant), sensor nodes with
// their elements (input channel, sensor-model filter parameters fc, fb, G,
// sensitivity, carrier phases where characterized). Read-only.
#include <QLabel>
#include <QTreeWidget>
#include <QWidget>

#include "core/rig.h"

namespace metrack::ui {

class RigView : public QWidget {
  Q_OBJECT
 public:
  explicit RigView(QWidget* parent = nullptr);
  // origin: where the rig came from ("sim (gait 1.0 m/s, …)", a file path).
  void setRig(const Rig& rig, const QString& origin);
  QTreeWidget* tree() const { return tree_; }

 private:
  QLabel* origin_ = nullptr;
  QTreeWidget* tree_ = nullptr;
};

}  // namespace metrack::ui
