#pragma once
// Review's "Knee angles" tab (docs/user/review-and-export.md#knee-angles): the
// static-trial chooser, and the knee angles of the range that io::run_gait
// computes with it (io/jobs/gait.h): per-frame traces of both legs' flexion
// and each leg's stride-normalized mean ± SD (0–100 %, 101 points), left red,
// right blue, with the range of motion per leg. No computing here: it shows
// a GaitJobResult.
#include <optional>

#include <QString>
#include <QWidget>

#include "io/jobs/gait.h"

class QLabel;
class QLineEdit;
class QPushButton;

namespace metrack::ui {

class PlotWidget;

class KneeAnglesTab : public QWidget {
  Q_OBJECT

 public:
  explicit KneeAnglesTab(QWidget* parent = nullptr);

  // The static trial's path; empty = none chosen. Setting it clears the
  // shown result (it was of another static trial).
  QString staticTrial() const;
  void setStaticTrial(const QString& path);
  // Shows a result (with knee angles) or clears the plots (nullopt).
  void setResult(const std::optional<io::GaitJobResult>& result);
  // Shows an error in place of the summary.
  void setError(const QString& text);
  void setComputeEnabled(bool on);

  // For tests: the plots, their curves and the summary.
  PlotWidget* tracePlot() const { return trace_plot_; }
  PlotWidget* stridePlot() const { return stride_plot_; }
  int traceCurve(gait::Leg leg) const;
  int meanCurve(gait::Leg leg) const;
  QLabel* summary() const { return summary_; }

 signals:
  void chooseRequested();   // "Choose static trial…"
  void computeRequested();  // "Knee angles of the range"
  void staticTrialChanged(const QString& path);

 private:
  QLineEdit* static_path_ = nullptr;
  QPushButton* choose_ = nullptr;
  QPushButton* clear_ = nullptr;
  QPushButton* compute_ = nullptr;
  QLabel* summary_ = nullptr;
  PlotWidget* trace_plot_ = nullptr;
  PlotWidget* stride_plot_ = nullptr;
  // Per leg (index(Leg)): the trace, and the mean, mean + SD, mean - SD.
  int trace_[2] = {-1, -1};
  int mean_[2] = {-1, -1}, upper_[2] = {-1, -1}, lower_[2] = {-1, -1};
};

}  // namespace metrack::ui
