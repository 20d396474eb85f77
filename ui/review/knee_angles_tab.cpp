#include "ui/review/knee_angles_tab.h"

#include <cmath>

#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QVBoxLayout>

#include "ui/plots/plot_widget.h"
#include "ui/review/review_colors.h"

namespace metrack::ui {

namespace {

const QColor& leg_color(gait::Leg leg) {
  return leg == gait::Leg::kLeft ? review_colors::kLeftLeg : review_colors::kRightLeg;
}

QString leg_name(gait::Leg leg) {
  return leg == gait::Leg::kLeft ? "left" : "right";
}

// "62.4 ± 1.3 deg" or "n/a".
QString mean_sd(const gait::Stats& s) {
  if (s.count == 0) return "n/a";
  QString t = QString::number(s.mean, 'f', 1);
  if (std::isfinite(s.sd)) t += QString(" ± %1").arg(s.sd, 0, 'f', 1);
  return t + " deg";
}

}  // namespace

KneeAnglesTab::KneeAnglesTab(QWidget* parent) : QWidget(parent) {
  setObjectName("kneeAnglesTab");
  auto* v = new QVBoxLayout(this);
  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel("Static trial:"));
  static_path_ = new QLineEdit;
  static_path_->setObjectName("staticTrialPath");
  static_path_->setReadOnly(true);
  static_path_->setPlaceholderText("none: choose a session of the subject standing still");
  static_path_->setToolTip(
      "A session of this subject and rig recorded with the task \"static\": its knee-pair "
      "orientations are the neutral posture (0 deg). Neither session is written.");
  row->addWidget(static_path_, 1);
  choose_ = new QPushButton("Choose static trial…");
  choose_->setObjectName("chooseStaticTrial");
  clear_ = new QPushButton("Clear");
  compute_ = new QPushButton("Knee angles of the range");
  compute_->setObjectName("computeKneeAngles");
  compute_->setToolTip(
      "Knee flexion, ab/adduction and rotation of the range (as metrack gait "
      "--static prints them)");
  for (QPushButton* b : {choose_, clear_, compute_}) row->addWidget(b);
  v->addLayout(row);
  summary_ = new QLabel("Choose a static trial, then compute the knee angles of the range.");
  summary_->setObjectName("kneeAnglesSummary");
  summary_->setWordWrap(true);
  summary_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  v->addWidget(summary_);

  auto* plots = new QHBoxLayout;
  trace_plot_ = new PlotWidget;
  trace_plot_->setObjectName("kneeTracePlot");
  trace_plot_->setXLabel("session time (s)");
  trace_plot_->setYLabel("knee flexion (deg)");
  trace_plot_->setYAuto(true, 10.0);
  stride_plot_ = new PlotWidget;
  stride_plot_->setObjectName("kneeStridePlot");
  stride_plot_->setXLabel("% of stride");
  stride_plot_->setYLabel("knee flexion (deg)");
  stride_plot_->setXRange(0.0, 100.0);
  stride_plot_->setYAuto(true, 10.0);
  for (const gait::Leg leg : gait::kLegs) {
    const auto i = static_cast<std::size_t>(gait::index(leg));
    trace_[i] = trace_plot_->addStaticCurve(leg_color(leg), leg_name(leg));
    QColor band = leg_color(leg);
    band.setAlpha(140);
    mean_[i] = stride_plot_->addStaticCurve(leg_color(leg), leg_name(leg) + " mean");
    upper_[i] = stride_plot_->addStaticCurve(band, leg_name(leg) + " + SD", true);
    lower_[i] = stride_plot_->addStaticCurve(band, leg_name(leg) + " − SD", true);
  }
  // One legend (the colours are the legs'); the summary says what the
  // stride plot's dashed lines are. A legend there would cover the swing peak.
  trace_plot_->setLegendVisible(true);
  stride_plot_->setLegendVisible(false);
  plots->addWidget(trace_plot_, 1);
  plots->addWidget(stride_plot_, 1);
  v->addLayout(plots, 1);

  connect(choose_, &QPushButton::clicked, this, &KneeAnglesTab::chooseRequested);
  connect(compute_, &QPushButton::clicked, this, &KneeAnglesTab::computeRequested);
  connect(clear_, &QPushButton::clicked, this, [this] { setStaticTrial({}); });
}

QString KneeAnglesTab::staticTrial() const {
  return static_path_->text();
}

void KneeAnglesTab::setStaticTrial(const QString& path) {
  if (path == static_path_->text()) return;
  static_path_->setText(path);
  setResult(std::nullopt);
  summary_->setText(path.isEmpty() ? "No static trial: the gait results have no knee angles."
                                   : "Static trial chosen: compute the knee angles of the range.");
  emit staticTrialChanged(path);
}

void KneeAnglesTab::setComputeEnabled(bool on) {
  compute_->setEnabled(on);
}

int KneeAnglesTab::traceCurve(gait::Leg leg) const {
  return trace_[gait::index(leg)];
}

int KneeAnglesTab::meanCurve(gait::Leg leg) const {
  return mean_[gait::index(leg)];
}

void KneeAnglesTab::setError(const QString& text) {
  setResult(std::nullopt);
  summary_->setText("Knee angles: " + text);
}

void KneeAnglesTab::setResult(const std::optional<io::GaitJobResult>& result) {
  std::vector<double> pct;
  for (int k = 0; k < gait::kCurvePoints; ++k) pct.push_back(k * 100.0 / (gait::kCurvePoints - 1));
  const bool have = result && result->has_knee_angles();
  QString text;
  for (const gait::Leg leg : gait::kLegs) {
    const auto i = static_cast<std::size_t>(gait::index(leg));
    if (!have) {
      trace_plot_->setCurveData(trace_[i], {}, {});
      for (const int c : {mean_[i], upper_[i], lower_[i]}) stride_plot_->setCurveData(c, {}, {});
      continue;
    }
    const gait::LegKneeAngles& k = result->knee_angles.leg(leg);
    trace_plot_->setCurveData(trace_[i], result->knee_angles.time_s, k.flexion_deg);
    if (!result->knee_angles.time_s.empty())
      trace_plot_->setXRange(result->knee_angles.time_s.front(), result->knee_angles.time_s.back());
    std::vector<double> hi = k.flexion.curve_mean_deg, lo = hi;
    for (std::size_t p = 0; p < hi.size(); ++p) {
      const double sd = std::isfinite(k.flexion.curve_sd_deg[p]) ? k.flexion.curve_sd_deg[p] : 0;
      hi[p] += sd;
      lo[p] -= sd;
    }
    stride_plot_->setCurveData(mean_[i], pct, k.flexion.curve_mean_deg);
    stride_plot_->setCurveData(upper_[i], pct, hi);
    stride_plot_->setCurveData(lower_[i], pct, lo);
    stride_plot_->setCurveName(
        mean_[i], QString("%1 mean, %2 strides").arg(leg_name(leg)).arg(k.flexion.range.count));
    text += QString(
                "%1 knee (%2): flexion range of motion %3, max %4; adduction range %5, "
                "rotation range %6.  ")
                .arg(leg_name(leg), QString::fromStdString(result->knee_pairs.names[i]),
                     mean_sd(k.flexion.range), mean_sd(k.flexion.max), mean_sd(k.adduction.range),
                     mean_sd(k.internal_rotation.range));
  }
  if (have) {
    text += QString(
                "Referred to the static trial %1 (joint coordinate system; flexion +). "
                "Range %2 – %3 s. Right: each leg's mean over its strides, dashed ± 1 SD.")
                .arg(QString::fromStdString(result->static_trial->path))
                .arg(result->from_s, 0, 'f', 2)
                .arg(result->to_s, 0, 'f', 2);
    for (const std::string& w : result->report.warnings)
      text += "\nwarning: " + QString::fromStdString(w);
    summary_->setText(text);
  }
  trace_plot_->refresh();
  stride_plot_->refresh();
}

}  // namespace metrack::ui
