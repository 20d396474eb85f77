#include "ui/live/pose_panel.h"

#include <cmath>

#include <QHeaderView>
#include <QVBoxLayout>

#include "core/pose.h"

namespace metrack::ui {

namespace {
constexpr int kColumns = 9;
}

PosePanel::PosePanel(const Rig& rig, QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  v->setContentsMargins(4, 4, 4, 4);
  note_ = new QLabel(this);
  note_->setWordWrap(true);
  v->addWidget(note_);
  table_ = new QTableWidget(rig.pair_count(), kColumns, this);
  table_->setObjectName("poseTable");
  table_->setHorizontalHeaderLabels(
      {"phases", "distance", "x", "y", "z", "azimuth", "elevation", "roll", "fit error"});
  QStringList rows;
  for (int a = 0; a < static_cast<int>(rig.actuators.size()); ++a)
    for (int s = 0; s < static_cast<int>(rig.sensors.size()); ++s)
      rows << QString::fromStdString(rig.pair_name(a, s));
  table_->setVerticalHeaderLabels(rows);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionMode(QAbstractItemView::NoSelection);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->verticalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  for (int r = 0; r < table_->rowCount(); ++r)
    for (int c = 0; c < kColumns; ++c) {
      auto* item = new QTableWidgetItem(QStringLiteral("—"));
      item->setTextAlignment(Qt::AlignCenter);
      table_->setItem(r, c, item);
    }
  v->addWidget(table_, 1);
  clear();
}

void PosePanel::clear() {
  for (int r = 0; r < table_->rowCount(); ++r)
    for (int c = 0; c < kColumns; ++c) table_->item(r, c)->setText(QStringLiteral("—"));
  posed_ = 0;
  note_->setText(
      "Sensor centre in the actuator's frame (cm, hemisphere +x) and the sensor's orientation "
      "there "
      "(azimuth, elevation, roll). Needs absolute element phases: the rig's carrier_phase_deg from "
      "characterization (simulated rig: tick \"characterized sensors\").");
}

QString PosePanel::cellText(int pair, int column) const {
  return table_->item(pair, column)->text();
}

void PosePanel::show(const FrameResult& result) {
  posed_ = 0;
  for (int p = 0; p < table_->rowCount() && p < static_cast<int>(result.pairs.size()); ++p) {
    const PairResult& r = result.pairs[static_cast<std::size_t>(p)];
    const auto set = [&](int c, const QString& t) { table_->item(p, c)->setText(t); };
    set(0, r.phase_source == PhaseSource::kRig           ? "rig (absolute)"
           : r.phase_source == PhaseSource::kCalibration ? "calibration: no pose"
                                                         : "from the data: no pose");
    set(1, r.valid ? QString("%1 cm").arg(100.0 * r.distance_m, 0, 'f', 1) : QStringLiteral("n/a"));
    if (!(r.valid && r.pose_valid)) {
      for (int c = 2; c < kColumns; ++c) set(c, QStringLiteral("—"));
      if (r.valid && r.phase_source == PhaseSource::kRig) set(8, "not a rotation");
      continue;
    }
    ++posed_;
    const Eigen::Vector3d pos = hemisphere_position(r.pose);
    for (int k = 0; k < 3; ++k) set(2 + k, QString("%1").arg(100.0 * pos(k), 0, 'f', 1));
    const Eigen::Vector3d angles = azimuth_elevation_roll_deg(r.pose.rotation.transpose());
    for (int k = 0; k < 3; ++k) set(5 + k, QString("%1°").arg(angles(k), 0, 'f', 1));
    set(8, QString("%1").arg(r.pose.orthogonality_error, 0, 'f', 3));
  }
}

}  // namespace metrack::ui
