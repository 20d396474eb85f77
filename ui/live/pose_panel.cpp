#include "ui/live/pose_panel.h"

#include <cmath>

#include <QHeaderView>
#include <QVBoxLayout>

#include "core/pose.h"

namespace metrack::ui {

namespace {
constexpr int kColumns = 11;
constexpr double kDegPerRad = 57.29577951308232;

const char* kBoundTip =
    "The Cramér–Rao bound of this frame's pose: the root mean square orientation and position "
    "error that no unbiased estimate can beat, given each field entry's noise as the noise "
    "probes measure it (docs/dev/architecture.md#pose-bound).";
const char* kEstimateTip =
    "This frame's error estimate: the bound scaled by how far the field departs from the "
    "dipole model at the fitted pose (the square root of the fit's reduced chi-square). It "
    "stays near the bound when the field is the dipole's plus noise and grows with model error "
    "(uncalibrated hardware, metal nearby, a disturbance). An estimate, not a guarantee; "
    "systematic errors that the dipole model can absorb do not show in it.";

QString quality_text(double angle_rad, double position_m) {
  // Two lines: the rows are tall enough, the columns narrow at 1366 pixels.
  return QString("%1°\n%2 mm").arg(kDegPerRad * angle_rad, 0, 'f', 2).arg(1e3 * position_m, 0, 'f', 1);
}
}  // namespace

PosePanel::PosePanel(const Rig& rig, QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  v->setContentsMargins(4, 4, 4, 4);
  note_ = new QLabel(this);
  note_->setWordWrap(true);
  v->addWidget(note_);
  table_ = new QTableWidget(rig.pair_count(), kColumns, this);
  table_->setObjectName("poseTable");
  table_->setHorizontalHeaderLabels(
      {"phases", "distance", "x", "y", "z", "azimuth", "elevation", "roll", "fit error", "bound",
       "est. error"});
  table_->horizontalHeaderItem(9)->setToolTip(kBoundTip);
  table_->horizontalHeaderItem(10)->setToolTip(kEstimateTip);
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
      if (c == 9) item->setToolTip(kBoundTip);
      if (c == 10) item->setToolTip(kEstimateTip);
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
      "(azimuth, elevation, roll), with the pose's quality: the bound (Cramér–Rao) and this "
      "frame's error estimate (est. error), orientation over position, root mean square. Needs absolute element "
      "phases: the rig's carrier_phase_deg from characterization (simulated rig: tick "
      "\"characterized sensors\").");
}

QString PosePanel::cellText(int pair, int column) const {
  return table_->item(pair, column)->text();
}

QString PosePanel::cellToolTip(int pair, int column) const {
  return table_->item(pair, column)->toolTip();
}

QString PosePanel::headerToolTip(int column) const {
  return table_->horizontalHeaderItem(column)->toolTip();
}

void PosePanel::show(const FrameResult& result) {
  posed_ = 0;
  for (int p = 0; p < table_->rowCount() && p < static_cast<int>(result.pairs.size()); ++p) {
    const PairResult& r = result.pairs[static_cast<std::size_t>(p)];
    const auto set = [&](int c, const QString& t) { table_->item(p, c)->setText(t); };
    set(0, r.pose_calibrated                              ? "rig, pose calibrated"
           : r.phase_source == PhaseSource::kRig           ? "rig (absolute)"
           : r.phase_source == PhaseSource::kCalibration ? "calibration: no pose"
                                                         : "from the data: no pose");
    set(1, r.valid ? QString("%1 cm").arg(100.0 * r.distance_m, 0, 'f', 1) : QStringLiteral("n/a"));
    if (!(r.valid && r.pose_valid)) {
      for (int c = 2; c < kColumns; ++c) set(c, QStringLiteral("—"));
      if (r.valid && (r.phase_source == PhaseSource::kRig || r.pose_calibrated)) set(8, "not a rotation");
      continue;
    }
    ++posed_;
    const Eigen::Vector3d pos = hemisphere_position(r.pose);
    for (int k = 0; k < 3; ++k) set(2 + k, QString("%1").arg(100.0 * pos(k), 0, 'f', 1));
    const Eigen::Vector3d angles = azimuth_elevation_roll_deg(r.pose.rotation.transpose());
    for (int k = 0; k < 3; ++k) set(5 + k, QString("%1°").arg(angles(k), 0, 'f', 1));
    set(8, QString("%1").arg(r.pose.orthogonality_error, 0, 'f', 3));
    const PoseQuality& q = r.pose_quality;
    set(9, q.valid ? quality_text(q.bound_angle_rad, q.bound_position_m) : QStringLiteral("n/a"));
    set(10, q.valid ? quality_text(q.estimate_angle_rad, q.estimate_position_m) : QStringLiteral("n/a"));
  }
}

}  // namespace metrack::ui
