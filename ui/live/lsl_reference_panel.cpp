#include "ui/live/lsl_reference_panel.h"

#include <QFormLayout>
#include <QSettings>

#include "core/error.h"
#include "io/lsl/rigid_body.h"

namespace metrack::ui {
namespace {

QString settings_key(const std::string& fingerprint) {
  return "live/lslReferenceMap/" + QString::fromStdString(fingerprint);
}

}  // namespace

LslReferencePanel::LslReferencePanel(QWidget* parent) : QGroupBox("Reference from motion capture (LSL)", parent) {
  setObjectName("lslReferencePanel");
  setCheckable(true);
  setChecked(false);
  auto* form = new QFormLayout(this);
  stream_ = new QLineEdit(this);
  stream_->setObjectName("lslReferenceStream");
  stream_->setPlaceholderText("stream name, e.g. Qualisys (metrack lsl list)");
  map_ = new QLineEdit(this);
  map_->setObjectName("lslReferenceMap");
  map_->setPlaceholderText("RB1=A0,RB2=S0,...");
  map_->setToolTip("Which rigid body is which node of the rig; remembered per rig");
  status_ = new QLabel(this);
  status_->setObjectName("lslReferenceStatus");
  status_->setWordWrap(true);
  form->addRow("Stream:", stream_);
  form->addRow("Bodies:", map_);
  form->addRow(status_);
}

lsl::ReferenceInletOptions LslReferencePanel::options() const {
  lsl::ReferenceInletOptions o;
  o.stream_name = stream_->text().trimmed().toStdString();
  if (o.stream_name.empty()) throw Error("Reference from motion capture: give the LSL stream's name");
  o.map = lsl::parse_rigid_body_map(map().toStdString());
  return o;
}

QString LslReferencePanel::rememberedMap(const std::string& rig_fingerprint) {
  return QSettings().value(settings_key(rig_fingerprint)).toString();
}

void LslReferencePanel::rememberMap(const std::string& rig_fingerprint, const QString& map) {
  QSettings().setValue(settings_key(rig_fingerprint), map);
}

void LslReferencePanel::setStatus(const QString& text, bool problem) {
  status_->setText(text);
  status_->setStyleSheet(problem ? "color: #b00020" : "color: gray");
}

}  // namespace metrack::ui
