#include "ui/live/rig_view.h"

#include <cmath>

#include <QHeaderView>
#include <QVBoxLayout>

#include "core/units.h"

namespace metrack::ui {

namespace {
QTreeWidgetItem* row(QTreeWidgetItem* parent, const QString& name, const QString& value = {},
                     const QString& unit = {}) {
  auto* item = new QTreeWidgetItem(parent, QStringList{name, value, unit});
  return item;
}
QString num(double v, int decimals = 1) { return QString::number(v, 'f', decimals); }
QString axis(char a) { return QString(QChar(a)); }
}  // namespace

RigView::RigView(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  v->setContentsMargins(4, 4, 4, 4);
  origin_ = new QLabel("No rig yet: start a source or open a rig.json (File ▸ Open rig…).", this);
  origin_->setWordWrap(true);
  v->addWidget(origin_);
  tree_ = new QTreeWidget(this);
  tree_->setObjectName("rigTree");
  tree_->setColumnCount(3);
  tree_->setHeaderLabels({"item", "value", "unit"});
  tree_->setAlternatingRowColors(true);
  tree_->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  tree_->header()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
  v->addWidget(tree_, 1);
}

void RigView::setRig(const Rig& rig, const QString& origin) {
  origin_->setText("<b>Rig</b> from " + origin.toHtmlEscaped());
  tree_->clear();
  auto* acq = new QTreeWidgetItem(tree_, QStringList{"acquisition"});
  row(acq, "sample rate", num(rig.sample_rate_hz, 0), "Hz");
  row(acq, "frame size", QString::number(rig.frame_size), "samples");
  row(acq, "matched filter length L", QString::number(rig.matched_filter_length),
      QString("samples (%1 ms)").arg(1e3 * rig.matched_filter_length / rig.sample_rate_hz, 0, 'f', 1));
  row(acq, "estimate rate", num(rig.sample_rate_hz / rig.frame_size, 2), "Hz");
  row(acq, "input full scale", num(rig.input_full_scale_v, 3), "V");
  row(acq, "output full scale", num(rig.output_full_scale_v, 3), "V");
  row(acq, "shunt", num(rig.shunt_ohm, 3), "Ω");
  row(acq, "input channels needed", QString::number(rig.required_input_channels()));
  row(acq, "output channels needed", QString::number(rig.required_output_channels()));

  auto* acts = new QTreeWidgetItem(tree_, QStringList{"actuators", QString::number(rig.actuators.size())});
  for (const auto& a : rig.actuators) {
    auto* ai = row(acts, QString::fromStdString(a.name), QString::fromStdString(a.placement));
    row(ai, "drive", num(a.drive_rms_v, 2), "V rms");
    for (const auto& c : a.coils) {
      auto* ci = row(ai, "coil " + axis(c.axis), num(c.frequency_hz, 1), "Hz (carrier)");
      row(ci, "output channel", QString::number(c.output_channel));
      row(ci, "current (shunt) channel", QString::number(c.current_channel));
      row(ci, "coil constant K = N·A", QString::number(c.moment_per_ampere_m2, 'g', 4), "m² (A·m² per A)");
    }
  }

  auto* sens = new QTreeWidgetItem(tree_, QStringList{"sensor nodes", QString::number(rig.sensors.size())});
  for (const auto& s : rig.sensors) {
    auto* si = row(sens, QString::fromStdString(s.name),
                   QString::fromStdString(s.placement) + (s.kind.empty() ? "" : " · " + QString::fromStdString(s.kind)));
    for (const auto& e : s.elements) {
      auto* ei = row(si, "element " + axis(e.axis), QString("ch %1").arg(e.input_channel));
      row(ei, "center frequency fc", num(e.center_frequency_hz, 2), "Hz");
      row(ei, "bandwidth fb (−3 dB)", num(e.bandwidth_hz, 2), "Hz");
      row(ei, "gain G", num(e.gain_db, 1), "dB");
      row(ei, "sensitivity S", QString::number(e.sensitivity_v_per_t, 'f', 0), "V/T");
      if (e.carrier_phase_rad) {
        QStringList deg;
        for (double p : *e.carrier_phase_rad) deg << QString::number(rad_to_deg(p), 'f', 1);
        row(ei, "carrier phase", deg.join(", "), "° (per coil, rig order)");
      } else {
        row(ei, "carrier phase", "from the data", "(not characterized)");
      }
    }
  }
  tree_->expandAll();  // the filter parameters are what one opens the rig view for
}

}  // namespace metrack::ui
