#pragma once
// Pose: the full relative pose of every pair (docs/dev/architecture.md#pose),
// where the element phases are absolute (the rig's carrier_phase_deg, from
// characterization): the sensor's centre in the actuator's frame (cm,
// hemisphere +x: a dipole field is the same at -x) and its orientation there
// as azimuth, elevation and roll, with the fit error (how far the measured
// field matrix is from a rotation), and the pose's quality: the Cramér–Rao
// bound and the frame's error estimate (PairResult::pose_quality, core/pose_bound.h),
// each as orientation (degrees) / position (mm), with tooltips that say what they are.
// Pairs whose phases come from the data or from a calibration have signs known only
// up to a flip per entry: no pose (unless the calibration has a pose map and the rig
// absolute phases), and the row says why. Formats PairResult only; no DSP here.
#include <QLabel>
#include <QTableWidget>
#include <QWidget>

#include "core/pipeline.h"
#include "core/rig.h"

namespace metrack::ui {

class PosePanel : public QWidget {
  Q_OBJECT
 public:
  explicit PosePanel(const Rig& rig, QWidget* parent = nullptr);
  void show(const FrameResult& result);
  void clear();
  // Row = pair (rig order); column: 0 phases, 1 distance, 2-4 x y z, 5-7 az el roll, 8 error,
  // 9 bound, 10 error estimate.
  QString cellText(int pair, int column) const;
  QString cellToolTip(int pair, int column) const;
  QString headerToolTip(int column) const;
  int posedPairs() const { return posed_; }

 private:
  QTableWidget* table_ = nullptr;
  QLabel* note_ = nullptr;
  int posed_ = 0;
};

}  // namespace metrack::ui
